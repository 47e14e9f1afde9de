"""
The gait planner: plans requests for one node's settings and owns the caches that make it fast.

No ROS (the node in :mod:`gait_planner.planner_node` is a thin adapter). One request flows

    PlanRequest -> Target -> GaitChoice -> UnitGrid -> Trajectory -> PredictedMotion -> Plan

through :meth:`Planner.target` (:mod:`gait_planner.planning_targets`), :meth:`Planner.choose`
(a library gait or its reversal, an expression gait, or the library gait that best moves
along a direction goal), :meth:`Planner.unit_grid`, the trajectory steps of
:mod:`gait_planner.planning_trajectory` and the prediction of
:mod:`gait_planner.planning_prediction`. Compiled models, library specs, scaled gaits, one-cycle
simulations and check grids are cached in bounded least-recently-used maps of the planner
(:class:`PlannerCaches`), shared by the planners :meth:`Planner.with_overrides` makes.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable
import math
import re
import threading
from typing import Generic, TypeVar

from gait_mechanics.errors import GaitError, ModelError
from gait_mechanics.gaits import expression_gait, Gait, GaitSpec, library_gaits
from gait_mechanics.model import CompiledModel
from gait_mechanics.registry import load_system
from gait_mechanics.simulate import simulate, SimulationResult
import numpy as np

from gait_planner.planning_approach import JointSpec
from gait_planner.planning_prediction import glide, predict, PredictedMotion
from gait_planner.planning_records import (elide, GaitCacheKey, GaitChoice, GaitListing,
                                           GaitSummary, MeasuredMotion, MESSAGE_LIMIT, Plan,
                                           PlanError, PlannerOverrides, PlanRequest, Target,
                                           UnitGrid)
from gait_planner.planning_targets import for_running_robot, resolve
from gait_planner.planning_trajectory import (build_trajectory, check_gait_path,
                                              choose_period, request_numbers, TimedGait,
                                              Trajectory)

__all__ = ['BoundedCache', 'Planner', 'PlannerCaches']

K = TypeVar('K', bound=Hashable)
V = TypeVar('V')

#: Phases of the check grid of a gait at period 2*pi (plus its breakpoints).
_GRID_POINTS = 1201
_DIRECTION = re.compile(r'^\s*([+-]?)\s*([A-Za-z_][A-Za-z0-9_]*)\s*$')
#: What identifies a compiled model in the gait caches: its system and parameter values.
ModelKey = tuple[str, tuple[tuple[str, float], ...]]
GaitKey = tuple[ModelKey, GaitCacheKey]


class BoundedCache(Generic[K, V]):
    """A thread-safe map of at most ``size`` entries; the least recently used one goes first."""

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self._lock = threading.Lock()
        self._entries: OrderedDict[K, V] = OrderedDict()

    def get(self, key: K, compute: Callable[[], V]) -> V:
        """
        Return the value of ``key``, computed by ``compute()`` the first time.

        ``compute`` runs outside the lock (two threads may both compute; the first stored
        wins); an exception it raises is not cached.
        """
        with self._lock:
            if key in self._entries:
                self._entries.move_to_end(key)
                return self._entries[key]
        value = compute()
        with self._lock:
            value = self._entries.setdefault(key, value)
            self._entries.move_to_end(key)
            while len(self._entries) > self.size:
                self._entries.popitem(last=False)
            return value

    def __contains__(self, key: K) -> bool:
        with self._lock:
            return key in self._entries

    def __len__(self) -> int:
        with self._lock:
            return len(self._entries)


class PlannerCaches:
    """The caches of a planner; each bounded (a long-running node meets many requests)."""

    def __init__(self) -> None:
        self.models: BoundedCache[tuple[str, tuple[tuple[str, float], ...], str | None],
                                  CompiledModel] = BoundedCache(32)
        self.libraries: BoundedCache[str, tuple[GaitSpec, ...]] = BoundedCache(64)
        self.scaled: BoundedCache[GaitKey, Gait] = BoundedCache(256)
        self.cycles: BoundedCache[GaitKey, SimulationResult] = BoundedCache(1024)
        self.grids: BoundedCache[GaitKey, UnitGrid] = BoundedCache(256)


def _model_key(model: CompiledModel) -> ModelKey:
    return model.system_id, tuple(sorted(model.parameters.items()))


class Planner:
    """
    Plans gait requests with a node's settings (:class:`PlannerOverrides`).

    :param overrides: the node's parameters (default: none, the robot files' settings).
    :param caches: caches to share (default: new ones).
    """

    def __init__(self, overrides: PlannerOverrides | None = None, *,
                 caches: PlannerCaches | None = None) -> None:
        self._overrides = overrides or PlannerOverrides()
        self.caches = caches or PlannerCaches()

    @property
    def overrides(self) -> PlannerOverrides:
        """Return the node's parameters this planner plans with."""
        return self._overrides

    def with_overrides(self, overrides: PlannerOverrides) -> Planner:
        """Return a planner with other settings and the same caches (self if they are equal)."""
        if overrides == self._overrides:
            return self
        return Planner(overrides, caches=self.caches)

    # --- request -> target ----------------------------------------------------------------
    def target(self, robot: str = '', system: str = '') -> Target:
        """Return what a request's robot and system fields name (both empty: the node's)."""
        return resolve(robot, system, self._overrides)

    def for_running_robot(self, request: PlanRequest) -> PlanRequest:
        """Return an ExecuteGait goal's request aimed at the node's robot (PlanError else)."""
        return for_running_robot(request, self._overrides)

    def model(self, target: Target) -> CompiledModel:
        """Return the compiled model of a target (cached; PlanError on a model error)."""
        def load() -> CompiledModel:
            try:
                return load_system(target.system, params=dict(target.params) or None,
                                   parameter_set=target.parameter_set)
            except ModelError as exc:
                raise PlanError(f'model of {target.system}: {exc}') from exc

        return self.caches.models.get((target.system, target.params, target.parameter_set),
                                      load)

    def library(self, system: str) -> tuple[GaitSpec, ...]:
        """Return the library gait specs of a system (cached; PlanError on a gait error)."""
        def load() -> tuple[GaitSpec, ...]:
            try:
                return tuple(library_gaits(system))
            except GaitError as exc:
                raise PlanError(str(exc)) from exc

        return self.caches.libraries.get(system, load)

    def list_gaits(self, robot: str, system: str) -> GaitListing:
        """
        Return the library gaits of a robot's or a system's model.

        Both empty: no gaits (the ListGaits convention: systems and robots only).

        :raises PlanError: On an unknown robot or system, or when the library is not available.
        """
        if not robot and not system:
            return GaitListing((), 'give a robot or a system to list its gaits')
        target = self.target(robot, system)
        out = []
        for spec in self.library(target.system):
            exprs = tuple(getattr(spec.gait, 'expressions', ()) or ())
            sign = {1: '+', -1: '-'}.get(spec.claim.sign, '')
            out.append(GaitSummary(
                name=spec.name, system=target.system, description=spec.description,
                source=spec.source, claim=f'{sign}{spec.claim.direction}',
                gait_type=spec.claim.gait_class, reconstruction=bool(spec.reconstruction),
                expressions=exprs))
        where = f'robot {target.robot}' if target.robot else f'system {target.system}'
        return GaitListing(tuple(out), f'{len(out)} library gaits of {where} ({target.system})')

    def warm_up(self) -> None:
        """
        Load the node's robot, compile its model and simulate its library gaits now.

        :raises PlanError: When the robot or its model cannot be loaded.
        """
        target = self.target(self._overrides.robot, '')  # the operator's: id or path
        model = self.model(target)
        for spec in self.library(target.system):
            for reverse in (False, True):
                try:
                    self.cycle(model, self._library_choice(model, spec, reverse, 1.0, ''))
                except PlanError:
                    continue

    # --- target -> gait choice ------------------------------------------------------------
    def choose(self, request: PlanRequest, target: Target, model: CompiledModel,
               scale: float) -> GaitChoice:
        """
        Return the gait a request asks for, at period 2*pi and amplitude ``scale``.

        :raises PlanError: Unless exactly one of gait, expressions and direction_goal is given,
            or on an unknown gait, a bad expression or a direction no gait moves along.
        """
        given = [name for name, value in (('gait', request.gait),
                                          ('expressions', request.expressions),
                                          ('direction_goal', request.direction_goal)) if value]
        if len(given) != 1:
            raise PlanError('give exactly one of gait, expressions or direction_goal (got '
                            f'{" and ".join(given) or "none"}); list the gaits with gaitctl '
                            f'list {target.robot or target.system} (or the ListGaits service).')
        if request.direction_goal:
            return self.choose_direction(model, request.direction_goal, scale)
        if request.gait:
            return self._named_choice(request.gait, target, model, scale)
        try:
            gait = expression_gait(target.system, request.expressions,
                                   params=dict(target.params) or None,
                                   parameter_set=target.parameter_set)
        except GaitError as exc:
            raise PlanError(f'expressions: {elide(exc, MESSAGE_LIMIT // 2, quote=False)}') \
                from exc
        key: GaitCacheKey = ('expressions', tuple(request.expressions), scale)
        return GaitChoice(self._scaled(model, gait, key), 'planned the expression gait', key)

    def _named_choice(self, name: str, target: Target, model: CompiledModel,
                      scale: float) -> GaitChoice:
        """Return the library gait ``name`` (``NAME_reversed``: its reversal)."""
        specs = self.library(target.system)
        names = [s.name for s in specs]
        base, reverse = name, False
        if base not in names and base.endswith('_reversed') and base[:-9] in names:
            base, reverse = base[:-9], True
        if base not in names:
            raise PlanError(f'gait: unknown gait {elide(name)} for {target.system}; known '
                            f'gaits: {", ".join(names)} (gaitctl list '
                            f'{target.robot or target.system}, or the ListGaits service).')
        return self._library_choice(model, specs[names.index(base)], reverse, scale,
                                    f'planned {name!r}')

    def _library_choice(self, model: CompiledModel, spec: GaitSpec, reverse: bool,
                        scale: float, label: str) -> GaitChoice:
        gait = spec.gait.reversed() if reverse else spec.gait
        key: GaitCacheKey = (spec.name, reverse, scale)
        return GaitChoice(self._scaled(model, gait, key), label, key)

    def choose_direction(self, model: CompiledModel, goal: str, scale: float = 1.0
                         ) -> GaitChoice:
        """
        Pick the library gait (or its reversal) whose net motion per cycle points along ``goal``.

        The score of a candidate is the cosine between its net motion per cycle (fiber
        coordinates, starting at the identity at rest) and the goal axis; reversals are
        simulated too (for systems with momentum a reversed gait need not undo the motion).

        :returns: the choice, with its one-cycle simulation.
        :raises PlanError: on a bad goal or when no gait moves that way.
        """
        sign, axis = _parse_goal(goal, tuple(model.fiber_coordinates))
        goal = f'{"-" if sign < 0 else "+"}{model.fiber_coordinates[axis]}'  # parsed, bounded
        best: tuple[tuple[float, float], GaitChoice, SimulationResult] | None = None
        for spec in self.library(model.system_id):
            for reverse in (False, True):
                how = f'{spec.name!r} reversed' if reverse else f'{spec.name!r}'
                choice = self._library_choice(model, spec, reverse, scale, how)
                try:
                    cycle = self.cycle(model, choice)
                except PlanError:
                    continue
                net = np.asarray(cycle.net, float)
                norm = float(np.linalg.norm(net))
                along = sign * float(net[axis])
                if norm < 1e-9 or along <= 1e-9:
                    continue
                if best is None or (along / norm, along) > best[0]:
                    best = ((along / norm, along), choice, cycle)
        if best is None:
            raise PlanError(f'direction_goal {goal!r}: no library gait of {model.system_id} '
                            '(nor its reversal) moves that way.')
        (cosine, _), choice, cycle = best
        shown = ', '.join(f'{c}={v:+.4g}'
                          for c, v in zip(model.fiber_coordinates, cycle.net, strict=True))
        label = (f'direction goal {goal}: chose {choice.label} (net per cycle {shown}; '
                 f'alignment {cosine:.3f})')
        return GaitChoice(choice.gait, label, choice.key, cycle)

    def _scaled(self, model: CompiledModel, gait: Gait, key: GaitCacheKey) -> Gait:
        """
        Return the gait at period 2*pi and amplitude ``key[-1]``.

        Cached: rebuilding an expression gait recompiles its expressions.
        """
        scale = key[-1]
        if scale == 1.0 and abs(float(gait.period) - 2 * math.pi) < 1e-12:
            return gait
        # The parameters too: an expression gait may use them, and robots of one system differ.
        return self.caches.scaled.get((_model_key(model), key),
                                      lambda: gait.with_(scale=scale, period=2 * math.pi))

    def cycle(self, model: CompiledModel, choice: GaitChoice) -> SimulationResult:
        """
        Return one cycle of the chosen gait simulated from rest at the identity (cached).

        The net motion per cycle does not depend on the period: the reduced equations are
        invariant under time scaling when rho starts at 0.
        """
        if choice.cycle is not None:
            return choice.cycle

        def run() -> SimulationResult:
            try:
                return simulate(model, choice.gait, 1)
            except GaitError as exc:
                raise PlanError(str(exc)) from exc

        return self.caches.cycles.get((_model_key(model), choice.key), run)

    def unit_grid(self, model: CompiledModel, choice: GaitChoice) -> UnitGrid:
        """
        Return the chosen gait (at period 2*pi) on its check grid (cached, read-only arrays).

        Every request for the same gait checks the same path: the period only rescales the
        times and the rates.
        """
        gait = choice.gait

        def evaluate() -> UnitGrid:
            s = np.unique(np.concatenate([np.linspace(0.0, 2 * math.pi, _GRID_POINTS),
                                          gait.breakpoints(1)]))
            grid = UnitGrid(s, gait.r(s), gait.r_dot(s), gait.r_ddot(s))
            for a in (grid.s, grid.r, grid.r_dot, grid.r_ddot):
                a.setflags(write=False)  # shared between requests
            return grid

        return self.caches.grids.get((_model_key(model), choice.key), evaluate)

    # --- the plan -------------------------------------------------------------------------
    def plan(self, request: PlanRequest, *, current_joints: dict[str, float] | None = None,
             motion: MeasuredMotion | None = None) -> Plan:
        """
        Plan a request: validate it, sample the gait into knots, prepend the approach, predict.

        :param request: the GaitRequest fields.
        :param current_joints: measured joint positions by name (the approach starts there;
            when unknown the approach starts at the gait's start, at rest).
        :param motion: the measured body twist and joint velocities: the prediction starts
            from the momentum they show (eq. 5.9), e.g. a snakeboard still gliding after the
            previous gait; without them from zero momentum (the message says so).
        :raises PlanError: When the request is invalid or cannot be planned (message says why).
        """
        try:
            return self._plan(request, current_joints, motion)
        except (ModelError, GaitError) as exc:
            raise PlanError(f'cannot plan this request: {elide(exc, 400, quote=False)}') \
                from exc

    def _plan(self, request: PlanRequest, current_joints: dict[str, float] | None,
              motion: MeasuredMotion | None) -> Plan:
        target = self.target(request.robot, request.system)
        numbers = request_numbers(request, target)
        model = self.model(target)
        choice = self.choose(request, target, model, numbers.scale)
        joints = target.joints or JointSpec.identity(tuple(model.base_coordinates))
        notes: list[str] = []
        grid = self.unit_grid(model, choice)
        name = choice.gait.name
        period = choose_period(joints, grid, name, numbers.period, target.default_period,
                               notes)
        distance = check_gait_path(model, joints, grid, period, name)
        cycle = self.cycle(model, choice)
        trajectory = build_trajectory(model, joints, TimedGait(choice.gait, period),
                                      numbers.cycles, target.knot_spacing, current_joints,
                                      distance, notes)
        predicted = predict(model, joints, trajectory, motion, notes)
        return _plan_record(target, model, joints, choice.label, cycle, trajectory, predicted,
                            notes)


def _parse_goal(goal: str, coordinates: tuple[str, ...]) -> tuple[int, int]:
    """Return (sign, axis index) of a direction goal such as '+x' or '-theta'."""
    match = _DIRECTION.match(goal)
    valid = ', '.join(f'{s}{c}' for c in coordinates for s in '+-')
    if not match or match.group(2) not in coordinates:
        raise PlanError(f'direction_goal: {elide(goal)} is not a direction of this system; '
                        f'valid goals: {valid}.')
    return (-1 if match.group(1) == '-' else 1), coordinates.index(match.group(2))


def _message(target: Target, label: str, trajectory: Trajectory, glides: str,
             notes: list[str]) -> str:
    """Return the plan's message: what was planned, then the notes, then the glide."""
    cycles, period = trajectory.cycles, trajectory.gait.period
    Ta, Td = trajectory.approach.duration, trajectory.departure.duration
    if label.startswith('direction goal'):
        first = f'{label}; {cycles} cycle(s) of {period:g} s after a {Ta:.3f} s approach'
    else:
        rest = 'until the joints rest' if glides else 'to rest'
        first = (f'{label} for {target.robot or target.system}: {cycles} cycle(s) of '
                 f'{period:g} s after a {Ta:.3f} s approach '
                 f'({trajectory.approach.limited_by}), then {Td:.3f} s {rest}; '
                 f'{trajectory.times.size - 1} knots')
    return '; '.join([first, *notes, *([glides] if glides else [])]) + '.'


def _plan_record(target: Target, model: CompiledModel, joints: JointSpec, label: str,
                 cycle: SimulationResult, trajectory: Trajectory, predicted: PredictedMotion,
                 notes: list[str]) -> Plan:
    """Return the Plan of a trajectory and its prediction (knots without the start at t = 0)."""
    pred = predicted.motion
    xi_end = np.asarray(pred.xi)[-1]
    glides = glide(model.group.name, xi_end, None if pred.rho is None else pred.rho[:, -1])
    q, v, a = trajectory.q, trajectory.v, trajectory.a
    return Plan(
        robot=target.robot, system=target.system, gait=trajectory.gait.name,
        message=_message(target, label, trajectory, glides, notes),
        joint_names=joints.names,
        times=trajectory.times[1:], positions=q[:, 1:].T, velocities=v[:, 1:].T,
        accelerations=a[:, 1:].T, approach_duration=trajectory.approach.duration,
        period=trajectory.gait.period, cycles=trajectory.cycles,
        departure_duration=trajectory.departure.duration,
        fiber_coordinates=tuple(model.fiber_coordinates), group=model.group.name,
        path_times=pred.t, path_poses=np.asarray(pred.g),
        net_displacement_per_cycle=tuple(float(x) for x in cycle.net),
        net_displacement=tuple(float(x) for x in pred.g[-1]),
        i_geo=tuple(float(x) for x in cycle.I_geo), i_dyn=tuple(float(x) for x in cycle.I_dyn),
        gait_type=str(cycle.gait_type),
        min_singular_distance=trajectory.min_singular_distance,
        cycle_poses=predicted.cycle_poses, cycle_displacements=predicted.cycle_displacements,
        initial_momentum=tuple(float(x) for x in predicted.rho0),
        final_body_velocity=tuple(float(x) for x in xi_end))
