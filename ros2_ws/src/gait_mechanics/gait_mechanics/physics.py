"""
An independent physics twin: a MuJoCo model generated from a system description.

The reduced prediction (:mod:`gait_mechanics.simulate`) and the twin both integrate the
equations the reduction derived; this module instead builds a multibody model from the
description alone (bodies, masses, inertias, placements as functions of the base variables,
wheels) and lets MuJoCo's own dynamics, contacts and friction move it.  Nothing of the
reduction (A, Gamma_bar, Sigma) enters the simulation; the reduced model only supplies the
starting body velocity of a gait that starts moving (eq. 5.9 with rho = 0: start at rest)
and the prediction it is compared with.

How the description becomes a kinematic tree (checked numerically at sample shapes, never
assumed):

- two bodies whose relative pose is constant are welded (a child body without a joint);
- a body whose pose relative to an already placed body depends on one base variable
  ``alpha_k`` as a rotation by ``+-alpha_k`` about a fixed axis through a fixed point is
  attached there by a hinge whose joint angle *is* ``alpha_k`` (the axis carries the sign,
  so the snakeboard's back wheel set, at ``-alpha1``, gets its own hinge tracking alpha1);
- anything else (a body whose placement depends on two base variables relative to every
  other body, a gearing ratio other than 1) cannot be represented: :class:`ModelError`.

The root body (the first body from which every other one can be reached) carries the fiber:

- SE(2) without wheels (the floating snakes): slides x, y and a hinge z, no gravity, no
  floor: a free-floating planar chain;
- SE(2) with wheels: slides x, y, z and a hinge z, gravity and a floor; the bodies are kept
  level (no roll or pitch, as the planar theory assumes).  Each
  :class:`~gait_mechanics.description.Wheel` becomes a real rolling body on the body it moves
  with: a sphere of radius ``wheel_radius`` on a hinge about its axle (perpendicular to the
  rolling direction), in frictional contact with the floor.  Rolling is free, sideways slip
  is resisted by Coulomb friction ``friction`` only: the no-slip constraint of Section 3.3 is
  the limit of high friction and slow motion, not an equation of the model;
- SO(2) (the pivoting snake): a hinge about z through the fiber origin (the bearing);
- SO(3) (the RR pivot): a ball joint at the fiber origin (the pivot); no gravity.

The shape joints are driven by servos: a position actuator (stiffness kp) and a velocity
actuator (damping kv) per hinge, tracking r(t) and r_dot(t) of the gait; the gains are set
from each joint's inertia for a servo bandwidth of ``servo_bandwidth`` rad/s.

What the generated model adds to the description (and the reduction does not have): wheel
bodies of mass ``wheel_mass_ratio`` times the system's mass (their spin inertia resists
rolling a little), and an inertia of ``1e-9`` (kg m^2, per axis) for point masses and massless
bodies, which MuJoCo needs for every moving body.

``mujoco`` is an optional dependency (``pip install gait_mechanics[physics]``): it is
imported when a model is built, and a missing package is a :class:`ModelError` saying so.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
import math
import time
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from gait_mechanics.errors import GaitError, ModelError

__all__ = [
    'PhysicsModel',
    'PhysicsResult',
    'PhysicsState',
    'PhysicsTwin',
    'build_physics_model',
    'import_mujoco',
    'run_physics',
]

#: Inertia (kg m^2, each axis) given to point masses and massless bodies.
EPS_INERTIA = 1e-9
#: Mass (kg) given to massless bodies.
EPS_MASS = 1e-9
_TOL = 1e-8


def import_mujoco() -> Any:
    """Return the mujoco module, or raise ModelError saying how to install it."""
    try:
        import mujoco
    except ImportError:
        raise ModelError('the physics twin needs the mujoco package: pip install '
                         "'gait_mechanics[physics]' (or mujoco, pinned in "
                         'requirements/python.txt).') from None
    return mujoco


# -- rigid-body helpers ---------------------------------------------------------------------
def _rotz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation about the unit ``axis``."""
    k = np.asarray(axis, float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * K @ K


def _quat(R: np.ndarray) -> np.ndarray:
    """Return the unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    t = float(np.trace(R))
    diag = [t, R[0, 0], R[1, 1], R[2, 2]]
    i = int(np.argmax(diag))
    if i == 0:
        w = math.sqrt(1.0 + t) / 2.0
        q = [w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w),
             (R[1, 0] - R[0, 1]) / (4 * w)]
    elif i == 1:
        x = math.sqrt(1.0 + 2 * R[0, 0] - t) / 2.0
        q = [(R[2, 1] - R[1, 2]) / (4 * x), x, (R[0, 1] + R[1, 0]) / (4 * x),
             (R[0, 2] + R[2, 0]) / (4 * x)]
    elif i == 2:
        y = math.sqrt(1.0 + 2 * R[1, 1] - t) / 2.0
        q = [(R[0, 2] - R[2, 0]) / (4 * y), (R[0, 1] + R[1, 0]) / (4 * y), y,
             (R[1, 2] + R[2, 1]) / (4 * y)]
    else:
        z = math.sqrt(1.0 + 2 * R[2, 2] - t) / 2.0
        q = [(R[1, 0] - R[0, 1]) / (4 * z), (R[0, 2] + R[2, 0]) / (4 * z),
             (R[1, 2] + R[2, 1]) / (4 * z), z]
    qa = np.array(q, dtype=float)
    return qa / np.linalg.norm(qa)


def _fmt(v: Sequence[float]) -> str:
    return ' '.join(f'{float(x):.17g}' for x in v)


@dataclass(frozen=True)
class _Placement:
    """Numeric pose of one description item (body or wheel) as a function of r."""

    name: str
    pose: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]  # r -> (p (3,), R (3, 3))
    mass: float = 0.0
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))


def _placements(desc: Any, values: Mapping[str, float]
                ) -> tuple[list[_Placement], list[_Placement]]:
    """Lambdify every body and wheel of ``desc`` with the parameter values substituted."""
    import sympy as sp

    subs = {sp.Symbol(k, real=True): float(v) for k, v in values.items()}
    base = list(desc.base)

    def sym(e: Any) -> Any:
        """Return a description's expression (parsed already) or number as sympy; never text."""
        if isinstance(e, sp.Basic):
            return e
        if isinstance(e, int | float) and not isinstance(e, bool):
            return sp.Float(e) if isinstance(e, float) else sp.Integer(e)
        raise TypeError(f'a description holds expressions and numbers, got {type(e).__name__}')

    def fn(exprs: list[Any]) -> Callable[[np.ndarray], np.ndarray]:
        exprs = [sym(e).subs(subs) for e in exprs]
        f = sp.lambdify(base, exprs, modules='numpy')
        return lambda r: np.array([float(v) for v in f(*np.asarray(r, float))], dtype=float)

    spatial = desc.group == 'SO(3)'
    bodies = []
    for b in desc.bodies:
        if spatial:
            fp, fR = fn(list(b.position)), fn(list(b.orientation))

            def pose(r: np.ndarray, fp: Any = fp, fR: Any = fR
                     ) -> tuple[np.ndarray, np.ndarray]:
                return fp(r), fR(r).reshape(3, 3)
            inertia = np.array(sp.Matrix(b.inertia).subs(subs), dtype=float)
        else:
            fpo = fn([*b.position, b.orientation])

            def pose(r: np.ndarray, fpo: Any = fpo) -> tuple[np.ndarray, np.ndarray]:
                v = fpo(r)
                return np.array([v[0], v[1], 0.0]), _rotz(v[2])
            izz = float(sym(b.inertia).subs(subs))
            inertia = np.diag([izz / 2.0, izz / 2.0, izz])
        mass = float(sym(b.mass).subs(subs))
        bodies.append(_Placement(b.name, pose, mass, inertia))
    wheels = []
    for w in desc.wheels:
        fpo = fn([*w.point, w.direction])

        def wpose(r: np.ndarray, fpo: Any = fpo) -> tuple[np.ndarray, np.ndarray]:
            v = fpo(r)
            return np.array([v[0], v[1], 0.0]), _rotz(v[2])
        wheels.append(_Placement(w.name, wpose))
    return bodies, wheels


def _relative(parent: _Placement, child: _Placement, r: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    pp, Rp = parent.pose(r)
    pc, Rc = child.pose(r)
    return Rp.T @ (pc - pp), Rp.T @ Rc


@dataclass(frozen=True)
class _Link:
    """How a child hangs off its parent: welded (axis None) or by a hinge of variable k."""

    parent: int
    pos: np.ndarray          # child frame origin in the parent frame at alpha_k = 0
    rot: np.ndarray          # child frame orientation in the parent frame at alpha_k = 0
    k: int | None = None     # base variable index of the hinge
    axis: np.ndarray | None = None   # hinge axis in the child frame
    anchor: np.ndarray | None = None  # hinge point in the child frame


def _samples(m: int, rng: np.random.Generator, n: int = 6) -> np.ndarray:
    return rng.uniform(-2.5, 2.5, size=(n, m))


def _try_link(parent: _Placement, child: _Placement, pidx: int, m: int,
              rng: np.random.Generator) -> _Link | None:
    """Return how ``child`` is attached to ``parent`` (module docstring), or None."""
    shapes = _samples(m, rng)
    rel = [_relative(parent, child, r) for r in shapes]
    d0, R0 = rel[0]
    if all(np.allclose(d, d0, atol=_TOL) and np.allclose(R, R0, atol=_TOL) for d, R in rel):
        return _Link(pidx, d0, R0)
    for k in range(m):
        def at(a: float, r: np.ndarray, k: int = k) -> tuple[np.ndarray, np.ndarray]:
            rr = np.array(r, float)
            rr[k] = a
            return _relative(parent, child, rr)
        # the pose must depend on alpha_k only
        ref = shapes[0]
        base_d, base_R = at(0.0, ref)
        if not all(np.allclose(at(0.0, r)[0], base_d, atol=_TOL)
                   and np.allclose(at(0.0, r)[1], base_R, atol=_TOL) for r in shapes[1:]):
            continue
        # Q(a) = R(a) R(0)^T is a rotation by a about a fixed axis u (sign in u)
        Q = at(math.pi / 2, ref)[1] @ base_R.T
        u = np.array([Q[2, 1] - Q[1, 2], Q[0, 2] - Q[2, 0], Q[1, 0] - Q[0, 1]]) / 2.0
        if not math.isclose(float(np.linalg.norm(u)), 1.0, abs_tol=1e-6):
            continue
        u = u / np.linalg.norm(u)
        angles = rng.uniform(-3.0, 3.0, size=6)
        if not all(np.allclose(at(a, ref)[1] @ base_R.T, _rot(u, a), atol=1e-7)
                   for a in angles):
            continue
        # d(a) = q + Rot(u, a) (d(0) - q): solve (I - Rot(u, a)) q = d(a) - Rot(u, a) d(0)
        rows, rhs = [], []
        for a in angles:
            Ra = _rot(u, a)
            rows.append(np.eye(3) - Ra)
            rhs.append(at(a, ref)[0] - Ra @ base_d)
        rows.append(np.outer(u, u))   # the pivot's component along the axis: that of d(0)
        rhs.append(u * float(u @ base_d))
        q, *_ = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)
        if not all(np.allclose(at(a, ref)[0], q + _rot(u, a) @ (base_d - q), atol=1e-7)
                   for a in angles):
            continue
        return _Link(pidx, base_d, base_R, k, base_R.T @ u, base_R.T @ (q - base_d))
    return None


def _tree(bodies: list[_Placement], m: int, desc_id: str) -> tuple[int, dict[int, _Link]]:
    """Return the root index and the link of every other body (module docstring)."""
    rng = np.random.default_rng(20260)
    for root in range(len(bodies)):
        links: dict[int, _Link] = {}
        placed = [root]
        changed = True
        while changed and len(placed) < len(bodies):
            changed = False
            for i in range(len(bodies)):
                if i in placed:
                    continue
                for p in placed:
                    link = _try_link(bodies[p], bodies[i], p, m, rng)
                    if link is not None:
                        links[i] = link
                        placed.append(i)
                        changed = True
                        break
        if len(placed) == len(bodies):
            return root, links
    raise ModelError(f'system {desc_id}: MuJoCo cannot build it: its bodies do not form a '
                     'tree of welds and single-variable hinges (a body placed by two base '
                     'variables relative to every other body, or a gearing ratio other than '
                     '1).')


# -- the model ------------------------------------------------------------------------------
@dataclass
class PhysicsModel:
    """
    A compiled MuJoCo model of a system and what maps it back to the description.

    :param system_id: catalog id.
    :param group: fiber group name.
    :param xml: the generated MJCF.
    :param model: the ``mujoco.MjModel``.
    :param shape_joints: per base variable, the MuJoCo joint ids it drives.
    :param root_pose: r -> (p, R) of the root body in the fiber frame at g = e.
    :param has_wheels: whether the model rolls on a floor.
    :param timestep: physics step, s.
    """

    system_id: str
    group: str
    xml: str
    model: Any
    shape_joints: list[list[int]]
    root_pose: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    root_body: int
    has_wheels: bool
    timestep: float
    wheel_bodies: list[int] = field(default_factory=list)
    wheel_radius: float = 0.05
    actuators: list[tuple[int, int, int]] = field(default_factory=list)  # (k, pos id, vel id)


def _inertial(mass: float, inertia: np.ndarray, pos: Sequence[float] = (0.0, 0.0, 0.0)
              ) -> str:
    mass = max(float(mass), EPS_MASS)
    full = np.array(inertia, float) + EPS_INERTIA * np.eye(3)
    vals = [full[0, 0], full[1, 1], full[2, 2], full[0, 1], full[0, 2], full[1, 2]]
    return f'<inertial pos="{_fmt(pos)}" mass="{mass:.17g}" fullinertia="{_fmt(vals)}"/>'


def _full_mass_matrix(mujoco: Any, mj: Any, data: Any, out: np.ndarray) -> None:
    """Fill ``out`` with the joint-space mass matrix (mj_fullM: the signature changed in 3.x)."""
    try:
        mujoco.mj_fullM(mj, data, out)
    except TypeError:
        mujoco.mj_fullM(mj, out, data.qM)


def _check_positive(value: float, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise GaitError(f'{what} must be a number, got {value!r}.') from None
    if not math.isfinite(v) or v <= 0.0:
        raise GaitError(f'{what} must be a positive finite number, got {value!r}.')
    return v


def build_physics_model(system: Any, params: Mapping[str, float] | None = None,
                        parameter_set: str | None = None, *, friction: float = 10.0,
                        timestep: float = 1e-3, servo_bandwidth: float | None = None,
                        wheel_radius: float | None = None,
                        wheel_mass_ratio: float = 1e-5,
                        noslip_iterations: int = 20) -> PhysicsModel:
    """
    Generate and compile the MuJoCo model of a catalog system (module docstring).

    :param system: catalog id or a :class:`~gait_mechanics.description.SystemDescription`.
    :param params: parameter overrides; ``parameter_set`` a named set.
    :param friction: Coulomb friction coefficient wheel/floor (> 0).
    :param timestep: physics step in seconds (> 0, at most 0.01).
    :param servo_bandwidth: servo natural frequency in rad/s (default 0.25 / timestep).
    :param wheel_radius: wheel radius in m (default 2 % of the largest body distance).
    :param wheel_mass_ratio: each wheel's mass as a fraction of the system's mass.
    :param noslip_iterations: MuJoCo's no-slip solver passes (removes the soft-contact
        creep; friction stays bounded by the friction cone).
    :raises GaitError: for bad numbers; :raises ModelError: for a description MuJoCo cannot
        build, or mujoco missing.
    """
    from gait_mechanics.catalog import get_description

    friction = _check_positive(friction, 'friction')
    timestep = _check_positive(timestep, 'timestep')
    if timestep > 0.01:
        raise GaitError(f'timestep must be at most 0.01 s, got {timestep!r}.')
    desc = get_description(system) if isinstance(system, str) else system
    system_id = desc.id
    if desc.drag:
        raise ModelError(f'system {system_id}: MuJoCo cannot build it: it is a viscous '
                         '(drag-dominated, inertia-free) system, and MuJoCo has no '
                         'resistive-force model of slender links (its fluid model is drag '
                         'on ellipsoids with inertia).')
    values = desc.resolve_parameters(params, parameter_set)
    mujoco = import_mujoco()
    bodies, wheels = _placements(desc, values)
    m = len(desc.base)
    root, links = _tree(bodies, m, system_id)
    spatial = desc.group == 'SO(3)'
    has_wheels = bool(wheels)
    r0 = np.zeros(m)
    scale = max([1e-3] + [float(np.linalg.norm(b.pose(r0)[0] - bodies[root].pose(r0)[0]))
                          for b in bodies])
    if wheel_radius is None:
        wheel_radius = 0.02 * max(scale, 0.5)
    wheel_radius = _check_positive(wheel_radius, 'wheel_radius')
    total_mass = sum(b.mass for b in bodies)
    root_p0, root_R0 = bodies[root].pose(r0)
    if desc.group != 'SE(2)':
        # the bearing (SO(2)) or the pivot (SO(3)) is on the root: it must not move with r
        for r in _samples(m, np.random.default_rng(11)):
            p, R = bodies[root].pose(r)
            if not (np.allclose(p, root_p0, atol=_TOL) and np.allclose(R, root_R0, atol=_TOL)):
                raise ModelError(f'system {system_id}: MuJoCo cannot build it: no body is '
                                 f'fixed to the {desc.group} fiber frame to carry the pivot.')

    # the wheels: on the body they move with
    wheel_parent: list[tuple[int, np.ndarray, np.ndarray]] = []
    rng = np.random.default_rng(7)
    for w in wheels:
        for i, b in enumerate(bodies):
            shapes = _samples(m, rng)
            rel = [_relative(b, w, r) for r in shapes]
            if all(np.allclose(d, rel[0][0], atol=_TOL) and np.allclose(R, rel[0][1], atol=_TOL)
                   for d, R in rel):
                wheel_parent.append((i, rel[0][0], rel[0][1]))
                break
        else:
            raise ModelError(f'system {system_id}: MuJoCo cannot build wheel {w.name}: it '
                             'moves with none of the bodies (a steered wheel needs a body of '
                             'its own).')

    children: dict[int, list[int]] = {}
    for i, link in links.items():
        children.setdefault(link.parent, []).append(i)
    joint_names: list[list[str]] = [[] for _ in range(m)]
    height = wheel_radius if has_wheels else 0.0
    viz = 0.04 * max(scale, 0.5)
    # the stiffest contact MuJoCo resolves stably: time constant two steps, critical damping
    solref = f'{2.0 * timestep:.17g} 1'

    def body_xml(i: int, indent: str) -> list[str]:
        b = bodies[i]
        out = []
        if i == root:
            if spatial or desc.group == 'SO(2)':
                pos, rot = root_p0, root_R0
            else:
                pos, rot = np.array([0.0, 0.0, height]), np.eye(3)
            out.append(f'{indent}<body name={quoteattr(b.name)} pos="{_fmt(pos)}" '
                       f'quat="{_fmt(_quat(rot))}">')
            anchor = rot.T @ (-pos)
            if spatial:
                out.append(f'{indent}  <joint name="fiber" type="ball" pos="{_fmt(anchor)}" '
                           'damping="0"/>')
            elif desc.group == 'SO(2)':
                out.append(f'{indent}  <joint name="fiber" type="hinge" pos="{_fmt(anchor)}" '
                           f'axis="{_fmt(rot.T @ np.array([0.0, 0.0, 1.0]))}"/>')
            else:
                out.append(f'{indent}  <joint name="fiber_x" type="slide" axis="1 0 0"/>')
                out.append(f'{indent}  <joint name="fiber_y" type="slide" axis="0 1 0"/>')
                if has_wheels:
                    out.append(f'{indent}  <joint name="fiber_z" type="slide" axis="0 0 1"/>')
                out.append(f'{indent}  <joint name="fiber_theta" type="hinge" axis="0 0 1"/>')
        else:
            link = links[i]
            out.append(f'{indent}<body name={quoteattr(b.name)} pos="{_fmt(link.pos)}" '
                       f'quat="{_fmt(_quat(link.rot))}">')
            if link.k is not None:
                jname = f'{desc.base[link.k].name}__{b.name}'
                joint_names[link.k].append(jname)
                out.append(f'{indent}  <joint name={quoteattr(jname)} type="hinge" '
                           f'pos="{_fmt(link.anchor)}" axis="{_fmt(link.axis)}"/>')
        out.append(f'{indent}  {_inertial(b.mass, b.inertia)}')
        out.append(f'{indent}  <geom type="sphere" size="{viz:.6g}" contype="0" '
                   'conaffinity="0" rgba="0.2 0.4 0.8 1"/>')
        for c in children.get(i, []):
            link = links[c]
            tip = link.pos if link.anchor is None else link.pos + link.rot @ link.anchor
            if float(np.linalg.norm(tip)) > 1e-6:  # a rod to the joint, for the viewer
                out.append(f'{indent}  <geom type="capsule" size="{viz / 3:.6g}" '
                           f'fromto="0 0 0 {_fmt(tip)}" contype="0" conaffinity="0" '
                           'rgba="0.6 0.6 0.6 1"/>')
            out.extend(body_xml(c, indent + '  '))
        for wi, (pi, d, R) in enumerate(wheel_parent):
            if pi != i:
                continue
            wm = wheel_mass_ratio * total_mass
            wI = 0.4 * wm * wheel_radius ** 2
            out.append(f'{indent}  <body name={quoteattr("wheel_" + wheels[wi].name)} '
                       f'pos="{_fmt(d)}" quat="{_fmt(_quat(R))}">')
            out.append(f'{indent}    <joint name={quoteattr("spin_" + wheels[wi].name)} '
                       'type="hinge" axis="0 1 0"/>')
            out.append(f'{indent}    {_inertial(wm, np.eye(3) * wI)}')
            out.append(f'{indent}    <geom name={quoteattr("tyre_" + wheels[wi].name)} '
                       f'type="sphere" size="{wheel_radius:.17g}" '
                       f'friction="{friction:.17g} 0 0" condim="3" solref="{solref}" '
                       'rgba="0.1 0.1 0.1 1"/>')
            out.append(f'{indent}  </body>')
        out.append(f'{indent}</body>')
        return out

    gravity = '0 0 -9.81' if has_wheels else '0 0 0'
    lines = [
        f'<mujoco model={quoteattr(system_id)}>',
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        f'  <option timestep="{timestep:.17g}" gravity="{gravity}" integrator="implicitfast" '
        f'cone="elliptic" noslip_iterations="{int(noslip_iterations)}" impratio="10">',
        '    <flag contact="enable"/>' if has_wheels else '    <flag contact="disable"/>',
        '  </option>',
        '  <worldbody>',
    ]
    if has_wheels:
        lines.append(f'    <geom name="floor" type="plane" size="0 0 1" '
                     f'friction="{friction:.17g} 0 0" condim="3" solref="{solref}"/>')
    lines.extend(body_xml(root, '    '))
    lines.append('  </worldbody>')
    if any(len(j) == 0 for j in joint_names):
        missing = [desc.base[k].name for k, j in enumerate(joint_names) if not j]
        raise ModelError(f'system {system_id}: MuJoCo cannot build it: no joint is driven by '
                         f'{", ".join(missing)}.')
    # servos: placeholder gains, set from the joint inertias below
    lines.append('  <actuator>')
    for names in joint_names:
        for j in names:
            lines.append(f'    <position name={quoteattr("kp_" + j)} joint={quoteattr(j)} '
                         'kp="1"/>')
            lines.append(f'    <velocity name={quoteattr("kv_" + j)} joint={quoteattr(j)} '
                         'kv="1"/>')
    lines.append('  </actuator>')
    lines.append('</mujoco>')
    xml = '\n'.join(lines) + '\n'
    try:
        mj = mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        raise ModelError(f'system {system_id}: MuJoCo rejected the generated model: '
                         f'{str(exc).splitlines()[0]}') from None
    # servo gains from the joint inertia at the start shape: kp = w^2 I_j, kv = 2 w I_j
    omega = float(servo_bandwidth) if servo_bandwidth is not None else 0.25 / timestep
    omega = _check_positive(omega, 'servo_bandwidth')
    data = mujoco.MjData(mj)
    mujoco.mj_forward(mj, data)
    M = np.zeros((mj.nv, mj.nv))
    _full_mass_matrix(mujoco, mj, data, M)
    Minv = np.linalg.inv(M)
    shape_joints: list[list[int]] = []
    actuators = []
    for k, names in enumerate(joint_names):
        ids = []
        for j in names:
            jid = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, j)
            ids.append(jid)
            # the inertia the servo feels: the rest of the system free, 1 / (M^-1)_jj, when it
            # floats or pivots; held, M_jj, on wheels (the constraints hold the fiber)
            dof = mj.jnt_dofadr[jid]
            inertia = float(M[dof, dof]) if has_wheels else 1.0 / float(Minv[dof, dof])
            kp, kv = omega ** 2 * inertia, 2.0 * omega * inertia
            ap = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_ACTUATOR, 'kp_' + j)
            av = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_ACTUATOR, 'kv_' + j)
            xml = xml.replace(f'name={quoteattr("kp_" + j)} joint={quoteattr(j)} kp="1"',
                              f'name={quoteattr("kp_" + j)} joint={quoteattr(j)} '
                              f'kp="{kp:.17g}"')
            xml = xml.replace(f'name={quoteattr("kv_" + j)} joint={quoteattr(j)} kv="1"',
                              f'name={quoteattr("kv_" + j)} joint={quoteattr(j)} '
                              f'kv="{kv:.17g}"')
            actuators.append((k, ap, av))
        shape_joints.append(ids)
    mj = mujoco.MjModel.from_xml_string(xml)
    wheel_ids = [mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, 'wheel_' + w.name)
                 for w in wheels]
    root_id = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, bodies[root].name)
    return PhysicsModel(system_id, desc.group, xml, mj, shape_joints, bodies[root].pose,
                        root_id, has_wheels, timestep, wheel_ids, wheel_radius, actuators)


# -- running a gait -------------------------------------------------------------------------
@dataclass(frozen=True)
class PhysicsResult:
    """
    The outcome of :func:`run_physics`.

    :param net: fiber coordinates after all cycles, from the identity (MuJoCo).
    :param predicted: the reduced prediction of the same run (eqs. 5.7-5.9).
    :param per_cycle: MuJoCo's fiber coordinates after each cycle, (cycles, l).
    :param com_drift: largest distance the centre of mass moved (no wheels, no pivot).
    :param max_tracking_error: largest |r_measured - r_commanded| over the run, rad.
    :param wall_time: seconds of MuJoCo stepping (real-time factor: duration / wall_time).
    """

    system: str
    gait: str
    cycles: int
    period: float
    friction: float | None
    timestep: float
    fiber_coordinates: tuple[str, ...]
    net: np.ndarray
    predicted: np.ndarray
    per_cycle: np.ndarray
    com_drift: float | None
    max_tracking_error: float
    wall_time: float
    steps: int
    #: mixed systems: largest |rho_MuJoCo - rho_predicted| over the run (rho from MuJoCo's
    #: body velocity by eq. 5.9) and the largest |rho_predicted|; else None
    rho_error: float | None = None
    rho_max: float | None = None

    def to_json(self) -> dict[str, Any]:
        """Return the object of ``gaitplan physics --json``."""
        return {
            'system': self.system, 'gait': self.gait, 'cycles': self.cycles,
            'fiber_coordinates': list(self.fiber_coordinates),
            'net': [float(v) for v in self.net],
            'predicted': [float(v) for v in self.predicted],
            'com_drift': None if self.com_drift is None else float(self.com_drift),
            'timestep': self.timestep,
            'period': self.period,
            'friction': self.friction,
            'per_cycle': np.asarray(self.per_cycle, float).tolist(),
            'max_tracking_error': self.max_tracking_error,
            'rho_error': self.rho_error,
            'rho_max': self.rho_max,
            'real_time_factor': (self.cycles * self.period / self.wall_time
                                 if self.wall_time > 0 else None),
        }


def _fiber_matrix(pm: PhysicsModel, data: Any, r: np.ndarray) -> np.ndarray:
    """Return g (4x4, world) from the root body's pose: T_root h(r)^-1."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(data.xmat[pm.root_body]).reshape(3, 3)
    T[:3, 3] = data.xpos[pm.root_body]
    p, R = pm.root_pose(r)
    Hinv = np.eye(4)  # h(r)^-1 of the rigid motion (R, p): (R^T, -R^T p)
    Hinv[:3, :3] = R.T
    Hinv[:3, 3] = -R.T @ p
    return T @ Hinv


def _fiber_coords(pm: PhysicsModel, G: np.ndarray, group: Any) -> np.ndarray:
    if pm.group == 'SE(2)':
        return np.array([G[0, 3], G[1, 3], math.atan2(G[1, 0], G[0, 0])])
    if pm.group == 'SO(2)':
        return np.array([math.atan2(G[1, 0], G[0, 0])])
    return np.asarray(group.coords(G[:3, :3]), float)


def _shape(pm: PhysicsModel, data: Any) -> np.ndarray:
    return np.array([data.qpos[pm.model.jnt_qposadr[ids[0]]] for ids in pm.shape_joints])


def _set_configuration(pm: PhysicsModel, data: Any, g4: np.ndarray, r: np.ndarray,
                       mujoco: Any) -> None:
    """Set qpos so that the fiber is g4 (4x4) and the shape r."""
    mj = pm.model
    for k, ids in enumerate(pm.shape_joints):
        for jid in ids:
            data.qpos[mj.jnt_qposadr[jid]] = r[k]
    p, R = pm.root_pose(r)
    H = np.eye(4)
    H[:3, :3] = R
    H[:3, 3] = p
    T = g4 @ H  # root pose in the world
    if pm.group == 'SE(2)':
        adr = mj.jnt_qposadr[mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, 'fiber_x')]
        data.qpos[adr] = T[0, 3]
        data.qpos[adr + 1] = T[1, 3]
        off = 2
        if pm.has_wheels:
            data.qpos[adr + 2] = 0.0
            off = 3
        data.qpos[adr + off] = math.atan2(T[1, 0], T[0, 0])
    else:
        jid = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, 'fiber')
        adr = mj.jnt_qposadr[jid]
        # the root's body frame is at its constant pose relative to the fiber frame, so the
        # joint rotation is the fiber's own
        if pm.group == 'SO(2)':
            data.qpos[adr] = math.atan2(g4[1, 0], g4[0, 0])
        else:
            data.qpos[adr:adr + 4] = _quat(g4[:3, :3])


def _group_matrix4(group: Any, name: str, q: np.ndarray) -> np.ndarray:
    G = np.eye(4)
    M = np.asarray(group.matrix(q), float)
    if name == 'SE(2)':
        G[:2, :2] = M[:2, :2]
        G[:2, 3] = M[:2, 2]
    elif name == 'SO(2)':
        G[:2, :2] = M
    else:
        G[:3, :3] = M
    return G


def _start_at_rest(pm: PhysicsModel, model: Any, data: Any, r0: np.ndarray, rd0: np.ndarray,
                   mujoco: Any) -> None:
    """
    Put the model at g = e, shape r0, moving as a system at rest does (eq. 5.9, rho = 0).

    The fiber velocity xi0 = -A(r0) rd0; the joint velocities are finite differences of the
    configuration along it, and each wheel spins at its rolling speed over its radius.
    """
    mj, group = pm.model, model.group
    r0 = np.asarray(r0, float)
    rd0 = np.asarray(rd0, float)
    xi0 = -np.asarray(model.A(r0), float).reshape(model.l, model.m) @ rd0
    eps = 1e-6
    qs = []
    for s in (-eps, eps):
        g4 = _group_matrix4(group, pm.group, group.exp(s * xi0))
        _set_configuration(pm, data, g4, r0 + s * rd0, mujoco)
        qs.append(np.array(data.qpos))
    qvel = np.zeros(mj.nv)
    mujoco.mj_differentiatePos(mj, qvel, 2 * eps, qs[0], qs[1])
    _set_configuration(pm, data, np.eye(4), r0, mujoco)
    data.qvel[:] = qvel
    mujoco.mj_forward(mj, data)
    vel = np.zeros(6)
    for wid in pm.wheel_bodies:
        mujoco.mj_objectVelocity(mj, data, mujoco.mjtObj.mjOBJ_BODY, wid, vel, 1)
        data.qvel[mj.body_dofadr[wid]] = vel[3] / pm.wheel_radius  # local x: rolling direction
    mujoco.mj_forward(mj, data)


def run_physics(system_id: str, gait: Any, cycles: int = 1, *,
                params: Mapping[str, float] | None = None, parameter_set: str | None = None,
                friction: float = 10.0, period: float | None = None, timestep: float = 1e-3,
                physics: PhysicsModel | None = None,
                servo_bandwidth: float | None = None) -> PhysicsResult:
    """
    Run ``cycles`` cycles of ``gait`` in MuJoCo from g = e, beside the reduced prediction.

    The start is the gait's r(0) with r_dot(0) and the body velocity of rest, xi = -A r_dot
    (eq. 5.9 with rho = 0), as :func:`gait_mechanics.simulate.simulate` starts.

    :raises GaitError: bad cycles, period, friction or timestep, an open or singular gait.
    :raises ModelError: a description MuJoCo cannot build, mujoco missing.
    """
    from gait_mechanics.gaits.base import check_period
    from gait_mechanics.model import load_model
    from gait_mechanics.simulate import _check_cycles, simulate

    n = _check_cycles(cycles)
    if period is not None:
        gait = gait.with_(period=check_period(period, 'period'))
    model = load_model(system_id, params, parameter_set)
    pred = simulate(model, gait, cycles=n)
    pm = physics if physics is not None else build_physics_model(
        system_id, params, parameter_set, friction=friction, timestep=timestep,
        servo_bandwidth=servo_bandwidth)
    mujoco = import_mujoco()
    mj = pm.model
    data = mujoco.MjData(mj)
    group = model.group
    r0 = gait.r(0.0)
    _start_at_rest(pm, model, data, r0, gait.r_dot(0.0), mujoco)
    com0 = np.array(data.subtree_com[0])
    check_com = not pm.has_wheels and pm.group == 'SE(2)'
    T = n * float(gait.period)
    steps = round(T / pm.timestep)
    ends = {round((c + 1) * float(gait.period) / pm.timestep) for c in range(n)}
    # commands at the start of each step, and the shape the gait wants at its end
    t_cmd = np.arange(steps + 1) * pm.timestep
    r_cmd, rd_cmd = gait.r(t_cmd), gait.r_dot(t_cmd)
    act_k = np.array([k for k, _, _ in pm.actuators], dtype=int)
    act_p = np.array([a for _, a, _ in pm.actuators], dtype=int)
    act_v = np.array([a for _, _, a in pm.actuators], dtype=int)
    shape_adr = np.array([mj.jnt_qposadr[ids[0]] for ids in pm.shape_joints], dtype=int)
    coords_prev = _fiber_coords(pm, _fiber_matrix(pm, data, r0), group)
    unwrapped = coords_prev.copy()
    per_cycle = []
    com = np.empty((steps, 3)) if check_com else None
    shapes = np.empty((steps, shape_adr.size))
    angle_idx = list(group.angle_indices) if pm.group != 'SO(3)' else []
    track_rho = bool(model.has_momentum) and pm.group == 'SE(2)'
    rho_t: list[float] = []
    rho_xi: list[np.ndarray] = []
    g_before = np.eye(4)
    # the fiber angle is read often enough to unwrap it (well below pi per read)
    stride = max(1, int(0.01 / pm.timestep))
    ctrl = data.ctrl
    start = time.perf_counter()
    for step in range(1, steps + 1):
        ctrl[act_p] = r_cmd[act_k, step - 1]
        ctrl[act_v] = rd_cmd[act_k, step - 1]
        mujoco.mj_step(mj, data)
        shapes[step - 1] = data.qpos[shape_adr]
        if com is not None:
            com[step - 1] = data.subtree_com[0]
        if track_rho and (step + 1) % stride == 0:
            g_before = _fiber_matrix(pm, data, shapes[step - 1])
        if step % stride == 0 or step in ends:
            if not np.all(np.isfinite(data.qpos)) or data.warning[
                    mujoco.mjtWarning.mjWARN_BADQACC].number:
                raise GaitError(f'the MuJoCo simulation of {system_id} diverged at '
                                f't = {data.time:.4g} s; try a smaller timestep or a longer '
                                'period.')
            c = _fiber_coords(pm, _fiber_matrix(pm, data, shapes[step - 1]), group)
            d = c - coords_prev
            for i in angle_idx:
                d[i] = (d[i] + math.pi) % (2 * math.pi) - math.pi
            unwrapped = unwrapped + d if angle_idx else c
            coords_prev = c
            if step in ends:
                per_cycle.append(unwrapped.copy())
            if track_rho and step % stride == 0 and step >= 2:
                # MuJoCo's body velocity over the last step (SE(2): g_before^-1 g)
                Rb, pb = g_before[:2, :2], g_before[:2, 3]
                G = _fiber_matrix(pm, data, shapes[step - 1])
                dp = Rb.T @ (G[:2, 3] - pb)
                dR = Rb.T @ G[:2, :2]
                rho_t.append(data.time - 0.5 * pm.timestep)
                rho_xi.append(np.array([dp[0], dp[1], math.atan2(dR[1, 0], dR[0, 0])])
                              / pm.timestep)
    wall = time.perf_counter() - start
    rho_err = rho_size = None
    if rho_xi:
        # the momentum MuJoCo's motion carries: eq. 5.9 solved for rho (as
        # simulate.momentum_from_velocity, all samples at once), at the middle of each step
        idx = np.rint(np.array(rho_t) / pm.timestep - 0.5).astype(int)  # step index
        r_mid = 0.5 * (shapes[idx] + shapes[idx - 1]).T
        rd = ((shapes[idx] - shapes[idx - 1]) / pm.timestep).T
        A = np.asarray(model.A(r_mid), float).reshape(model.l, model.m, -1)
        Gb = np.asarray(model.Gamma_bar(r_mid), float).reshape(model.l, -1, r_mid.shape[1])
        b = np.array(rho_xi).T + np.einsum('ijn,jn->in', A, rd)
        rho_mj = np.einsum('npi,in->np', np.linalg.pinv(Gb.transpose(2, 0, 1)), b)
        # the prediction's rho at the same times (it is sampled densely: linear interpolation)
        ref = np.array([np.interp(rho_t, pred.t, pred.rho[i]) for i in range(pred.rho.shape[0])])
        got = rho_mj.T
        rho_err = float(np.max(np.abs(got - ref)))
        rho_size = float(np.max(np.abs(ref)))
    net = per_cycle[-1]
    track = float(np.max(np.abs(shapes.T - r_cmd[:, 1:])))
    com_drift = float(np.max(np.linalg.norm(com - com0, axis=1))) if com is not None else None
    return PhysicsResult(system_id, gait.name, n, float(gait.period),
                         friction if pm.has_wheels else None, pm.timestep,
                         tuple(model.fiber_coordinates), np.asarray(net), np.asarray(pred.net),
                         np.asarray(per_cycle), com_drift, track, wall,
                         steps, rho_err, rho_size)


# -- a twin stepped by commands (for the mock bridge) --------------------------------------
@dataclass(frozen=True)
class PhysicsState:
    """
    The physics twin at one instant.

    :param time: simulated seconds since the start.
    :param r: measured shape (joint angles of the base variables), (m,).
    :param r_dot: measured shape velocity, (m,).
    :param g: fiber coordinates from the start (angles unwrapped), (l,).
    """

    time: float
    r: np.ndarray
    r_dot: np.ndarray
    g: np.ndarray


class PhysicsTwin:
    """
    MuJoCo stepped by stamped joint commands: the backend a mock bridge can wrap (no ROS).

    Between two commands each servo tracks the last command extrapolated with its velocity
    (``r + r_dot (t - stamp)``, a first-order hold, as a servo with velocity feed-forward);
    :meth:`follow` instead tracks the cubic Hermite from the last command to the new one
    (for a bridge that advances when the next command has arrived).
    :meth:`body_velocity` is the fiber's body velocity, for odometry.
    Starts at g = e at rest with shape ``r0``. ``snapshot``/``restore`` save and rewind the
    whole simulation state (for a bridge that revises motion made without commands).
    """

    def __init__(self, system_id: str, r0: Sequence[float], *,
                 params: Mapping[str, float] | None = None,
                 parameter_set: str | None = None, friction: float = 10.0,
                 timestep: float = 1e-3, physics: PhysicsModel | None = None) -> None:
        """Build (or take) the model and put it at rest at shape ``r0``."""
        from gait_mechanics.model import load_model

        self._mujoco = import_mujoco()
        self.model = load_model(system_id, params, parameter_set)
        self.physics = physics if physics is not None else build_physics_model(
            system_id, params, parameter_set, friction=friction, timestep=timestep)
        r0 = np.asarray(r0, dtype=float).ravel()
        if r0.size != int(self.model.m) or not np.all(np.isfinite(r0)):
            raise GaitError(f'r0 must be {self.model.m} finite values, got {r0.tolist()}.')
        self.data = self._mujoco.MjData(self.physics.model)
        _start_at_rest(self.physics, self.model, self.data, r0, np.zeros_like(r0),
                       self._mujoco)
        mj = self.physics.model
        self._adr = np.array([mj.jnt_qposadr[ids[0]] for ids in self.physics.shape_joints])
        self._dof = np.array([mj.jnt_dofadr[ids[0]] for ids in self.physics.shape_joints])
        self._k = np.array([k for k, _, _ in self.physics.actuators], dtype=int)
        self._p = np.array([a for _, a, _ in self.physics.actuators], dtype=int)
        self._v = np.array([a for _, _, a in self.physics.actuators], dtype=int)
        self._cmd = (0.0, r0.copy(), np.zeros_like(r0))
        self._angles = list(self.model.group.angle_indices) if self.physics.group != 'SO(3)' \
            else []
        self._g = _fiber_coords(self.physics, _fiber_matrix(self.physics, self.data, r0),
                                self.model.group)
        self._g_raw = self._g.copy()
        self._scratch: Any = None

    @property
    def time(self) -> float:
        """Return the simulated seconds since the start."""
        return float(self.data.time)

    def command(self, time: float, positions: Sequence[float],
                velocities: Sequence[float]) -> PhysicsState:
        """Advance to ``time`` under the previous command, then take this one."""
        p, v = self._checked(positions, velocities)
        state = self.advance(time)
        self._cmd = (float(time), p, v)
        return state

    def follow(self, time: float, positions: Sequence[float],
               velocities: Sequence[float]) -> PhysicsState:
        """
        Advance to ``time`` along the cubic Hermite from the previous command to this one.

        The servos track the cubic with the previous command's (position, velocity) at its
        stamp and this command's at ``time`` (as the reduced twin interpolates a command
        stream whose next sample has arrived), then this command is taken.
        """
        p1, v1 = self._checked(positions, velocities)
        t0, p0, v0 = self._cmd
        span = float(time) - t0
        if span > 0.0:
            self.advance(time, target=(p0, v0, p1, v1, span))
        self._cmd = (float(time), p1, v1)
        return self.state()

    def _checked(self, positions: Sequence[float], velocities: Sequence[float]
                 ) -> tuple[np.ndarray, np.ndarray]:
        p = np.asarray(positions, dtype=float).ravel()
        v = np.asarray(velocities, dtype=float).ravel()
        if p.size != self._adr.size or v.size != self._adr.size or \
                not (np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
            raise GaitError(f'a command needs {self._adr.size} finite positions and '
                            'velocities.')
        return p, v

    def advance(self, time: float, *, target: tuple[Any, ...] | None = None
                ) -> PhysicsState:
        """
        Step until the simulated time reaches ``time`` (not past it by a step).

        :param target: ``(p0, v0, p1, v1, T)``: track the cubic Hermite from the last
            command's stamp instead of its first-order hold (see :meth:`follow`).
        """
        from gait_mechanics.interpolation import cubic_hermite

        mj, data, mujoco = self.physics.model, self.data, self._mujoco
        t0, p, v = self._cmd
        dt = self.physics.timestep
        n = math.floor((float(time) - data.time) / dt + 1e-9)
        stride = max(1, int(0.01 / dt))
        if n > 0:
            tc = data.time + dt * np.arange(n) - t0
            if target is None:
                u = p[:, None] + v[:, None] * tc[None, :]
                du = np.repeat(v[:, None], n, axis=1)
            else:
                # The step grid lags the stamps by up to a step (stamps jitter): a step that
                # starts before t0 takes the cubic extrapolated there (within O(dt^3) of the
                # previous segment's), not the cubic's end value. Clamping it to p0 jerked the
                # servos once per command and moved a wheeled body by percents.
                p0, v0, p1, v1, span = target
                u, du, _ = cubic_hermite(p0[:, None], v0[:, None], p1[:, None], v1[:, None],
                                         span, tc[None, :])
            u, du = u[self._k], du[self._k]
        for i in range(1, n + 1):
            data.ctrl[self._p] = u[:, i - 1]
            data.ctrl[self._v] = du[:, i - 1]
            mujoco.mj_step(mj, data)
            if i % stride == 0 or i == n:
                self._read_fiber()
        if not np.all(np.isfinite(data.qpos)):
            raise GaitError(f'the MuJoCo simulation of {self.model.system_id} diverged at '
                            f't = {data.time:.4g} s.')
        return self.state()

    def _read_fiber(self) -> None:
        c = _fiber_coords(self.physics, _fiber_matrix(self.physics, self.data,
                                                      self.data.qpos[self._adr]),
                          self.model.group)
        if not self._angles:
            self._g = c
        else:
            d = c - self._g_raw
            for i in self._angles:
                d[i] = (d[i] + math.pi) % (2 * math.pi) - math.pi
            self._g = self._g + d
        self._g_raw = c

    def state(self) -> PhysicsState:
        """Return the current state."""
        return PhysicsState(float(self.data.time), np.array(self.data.qpos[self._adr]),
                            np.array(self.data.qvel[self._dof]), self._g.copy())

    def body_velocity(self) -> np.ndarray:
        """
        Return the body velocity xi = g^-1 g_dot of the fiber now (the description's body frame).

        A central difference of the fiber read back at the configuration moved by
        ``+-eps qvel`` (MuJoCo's own kinematics): (v_x, v_y, omega) for SE(2), (omega,) for
        SO(2), the body angular velocity for SO(3).
        """
        mujoco, mj = self._mujoco, self.physics.model
        if self._scratch is None:
            self._scratch = mujoco.MjData(mj)
        scratch, eps = self._scratch, 1e-6
        G = []
        for s in (-eps, eps):
            scratch.qpos[:] = self.data.qpos
            mujoco.mj_integratePos(mj, scratch.qpos, self.data.qvel, s)
            mujoco.mj_kinematics(mj, scratch)
            G.append(_fiber_matrix(self.physics, scratch, scratch.qpos[self._adr]))
        D = np.linalg.solve(G[0], G[1])  # g(-eps)^-1 g(+eps) = exp(2 eps xi)
        if self.physics.group == 'SE(2)':
            xi = [D[0, 3], D[1, 3], math.atan2(D[1, 0], D[0, 0])]
        elif self.physics.group == 'SO(2)':
            xi = [math.atan2(D[1, 0], D[0, 0])]
        else:
            W = 0.5 * (D[:3, :3] - D[:3, :3].T)
            xi = [W[2, 1], W[0, 2], W[1, 0]]
        return np.asarray(xi, dtype=float) / (2.0 * eps)

    def snapshot(self) -> tuple[Any, ...]:
        """Return everything needed to rewind to now."""
        mujoco = self._mujoco
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        buf = np.empty(mujoco.mj_stateSize(self.physics.model, spec))
        mujoco.mj_getState(self.physics.model, self.data, buf, spec)
        return buf, self._cmd, self._g.copy(), self._g_raw.copy()

    def restore(self, mark: tuple[Any, ...]) -> None:
        """Rewind to a :meth:`snapshot`."""
        mujoco = self._mujoco
        buf, self._cmd, g, g_raw = mark
        mujoco.mj_setState(self.physics.model, self.data, buf,
                           mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(self.physics.model, self.data)
        self._g, self._g_raw = g.copy(), g_raw.copy()
