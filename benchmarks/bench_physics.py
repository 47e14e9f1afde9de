"""
Benchmark of the MuJoCo physics twin: real-time factor per system, and the agreement table.

Run: ``scripts/env python benchmarks/bench_physics.py [--quick] [--table]``. Prints:

1. Real-time factor (simulated seconds per wall second) of ``run_physics`` per catalog system
   at its physics step (1 ms), one cycle of its first library gait: the MuJoCo steps plus
   the Python loop that sets the servo commands and reads the fiber; beside it the wall time
   of the reduced prediction of the same cycle (``gait_mechanics.simulate``), which is not a
   real-time integrator but the suite's other twin's core.
2. The mock bridge's twins side by side, per planar system: the reduced twin
   (``servo_bridge.twin.DigitalTwin``) and the MuJoCo twin (``servo_bridge.physics_twin``)
   driven by the same 100 Hz stamped command stream (one cycle of the first library gait):
   real-time factor, and the wall time of one ``command`` call (p50, p99), the in-process part
   of the command to ``/joint_states`` latency (``bench_nodes.py`` measures it over DDS).
3. With ``--table``: MuJoCo's net motion per cycle against the prediction for every planar
   library gait, at friction 1 and 10 and at the gait's own period and five times slower
   (the no-slip limit is high friction and slow execution). Columns: the largest coordinate
   difference, and the prediction's size for scale. This takes several minutes.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from gait_mechanics.catalog import SYSTEM_IDS
from gait_mechanics.gaits import library_gaits
from gait_mechanics.model import load_model
from gait_mechanics.physics import build_physics_model, run_physics
from gait_mechanics.simulate import simulate

PLANAR = ('floating_snake', 'pivoting_snake', 'kinematic_snake', 'trikke', 'snakeboard',
          'vi_snakeboard', 'four_link_snake')


def real_time_factors(quick: bool) -> None:
    """Print the real-time factor of the MuJoCo twin per system."""
    print(f'{"system":<16} {"nv":>3} {"bodies":>6} {"RTF mujoco":>11} '
          f'{"reduced s":>10}')
    for sid in SYSTEM_IDS:
        spec = library_gaits(sid)[0]
        gait = spec.gait.with_(period=2.0 if quick else float(spec.gait.period))
        pm = build_physics_model(sid)
        res = run_physics(sid, gait, 1, physics=pm)
        model = load_model(sid)
        t0 = time.perf_counter()
        simulate(model, gait, 1)
        red = time.perf_counter() - t0
        rtf = res.cycles * res.period / res.wall_time
        print(f'{sid:<16} {pm.model.nv:>3} {pm.model.nbody - 1:>6} {rtf:>11.1f} '
              f'{red:>10.3f}')


def bridge_twins(quick: bool) -> None:
    """Print the reduced and the MuJoCo bridge twins' speed on the same command stream."""
    from servo_bridge.physics_twin import PhysicsJointTwin
    from servo_bridge.twin import DigitalTwin, JointMap

    print(f'\n{"system":<16} {"twin":<8} {"RTF":>7} {"command p50":>12} {"p99":>9}')
    for sid in PLANAR:
        spec = library_gaits(sid)[0]
        gait = spec.gait.with_(period=2.0 if quick else float(spec.gait.period))
        m = len(gait.r(0.0))
        joints = JointMap(tuple(f'j{i}' for i in range(m)), (1.0,) * m, (0.0,) * m,
                          (-20.0,) * m, (20.0,) * m, (100.0,) * m)
        period = float(gait.period)
        stamps = np.linspace(0.0, period, round(100 * period) + 1)
        twins = (('reduced', DigitalTwin(load_model(sid), joints, initial_joints=gait.r(0.0))),
                 ('mujoco', PhysicsJointTwin(sid, joints, initial_joints=gait.r(0.0))))
        for name, twin in twins:
            calls = []
            start = time.perf_counter()
            for t in stamps:
                t0 = time.perf_counter()
                twin.command(1.8e9 + float(t), gait.r(float(t)), gait.r_dot(float(t)))
                calls.append(time.perf_counter() - t0)
            wall = time.perf_counter() - start
            c = 1e3 * np.array(calls)
            print(f'{sid:<16} {name:<8} {period / wall:>7.1f} {np.percentile(c, 50):>9.3f} ms '
                  f'{np.percentile(c, 99):>6.3f} ms', flush=True)


def agreement_table(quick: bool) -> None:
    """Print MuJoCo's net motion against the prediction for the planar library gaits."""
    print(f'\n{"system":<16} {"gait":<16} {"mu":>4} {"T":>6} {"|diff|max":>10} '
          f'{"|pred|max":>10}')
    for sid in PLANAR:
        floating = sid in ('floating_snake', 'four_link_snake', 'pivoting_snake')
        for spec in library_gaits(sid)[: 1 if quick else None]:
            T0 = float(spec.gait.period)
            for friction in ((10.0,) if floating else (1.0, 10.0)):
                for slow in (1.0, 5.0):
                    res = run_physics(sid, spec.gait, 1, friction=friction, period=slow * T0,
                                      parameter_set=spec.parameter_set)
                    diff = float(np.max(np.abs(res.net - res.predicted)))
                    size = float(np.max(np.abs(res.predicted)))
                    mu = '-' if floating else f'{friction:g}'
                    print(f'{sid:<16} {spec.name:<16} {mu:>4} {slow * T0:>6.1f} '
                          f'{diff:>10.4f} {size:>10.4f}', flush=True)


def main() -> None:
    """Run the benchmark."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--quick', action='store_true', help='short gaits, one per system')
    parser.add_argument('--table', action='store_true', help='also the agreement table')
    args = parser.parse_args()
    real_time_factors(args.quick)
    bridge_twins(args.quick)
    if args.table:
        agreement_table(args.quick)


if __name__ == '__main__':
    main()
