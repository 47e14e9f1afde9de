"""
Generated N-link chains: description files of floating, wheeled and viscous planar chains.

Links are numbered 1..N from tail to head, ``theta_j`` is link j's absolute angle and the base
variables are the relative joint angles ``alpha_i = theta_{i+1} - theta_i`` (i = 1..N-1,
counter-clockwise).  The body frame has its x axis along the reference link
``k = (N + 1) // 2`` (the middle link; link N for 'head', link 1 for 'tail') and its origin at
that link's centre ('middle', 'head', 'tail') or at the chain's centre of mass
('centre-of-mass').  Relative to the reference link, link j has the angle
``phi_j = alpha_k + ... + alpha_{j-1}`` (j > k) or ``-(alpha_j + ... + alpha_{k-1})`` (j < k)
and its centre is reached by walking along the links between.

- floating: link j is a uniform rod, mass m_j, inertia m_j l_j^2 / 12 about its centre;
- wheeled: as floating, plus a passive wheel set at the centre of each chosen link rolling
  along it (default: first, middle, last; three of them make the chain principally kinematic);
- viscous: drag links (resistive force theory), parameters c and drag_ratio, no masses.

:func:`chain_text` returns the file's YAML text, which :mod:`gait_mechanics.description_file`
reads like any user's file.
"""

from __future__ import annotations

from collections.abc import Sequence

from gait_mechanics.errors import ModelError

__all__ = ['FRAMES', 'KINDS', 'MAX_LINKS', 'chain_text', 'default_wheels']

KINDS: tuple[str, ...] = ('floating', 'wheeled', 'viscous')
FRAMES: tuple[str, ...] = ('middle', 'centre-of-mass', 'head', 'tail')
#: Most links of a generated chain.
MAX_LINKS = 20
#: Wheel sets the SE(2) fiber allows (independent no-slip constraints <= l = 3).
FIBER_WHEEL_LIMIT = 3


def default_wheels(n: int) -> tuple[int, ...]:
    """Return the default wheel links: first, middle, last (fewer for short chains)."""
    return tuple(sorted({1, (n + 1) // 2, n}))


def _num(value: float) -> str:
    return repr(float(value))


def _check_values(name: str, values: Sequence[float] | None, n: int) -> list[float] | None:
    if values is None:
        return None
    vals = [float(v) for v in values]
    if len(vals) != n:
        raise ModelError(f'--{name} needs {n} values (one per link), got {len(vals)}.')
    if any(not (v > 0 and v < float('inf')) for v in vals):
        raise ModelError(f'--{name} values must be positive and finite, got {vals!r}.')
    return vals


def chain_text(n: int, kind: str, *, lengths: Sequence[float] | None = None,
               masses: Sequence[float] | None = None, frame: str = 'middle',
               wheels: Sequence[int] | None = None, system_id: str | None = None) -> str:
    """
    Return the description file (YAML text) of an N-link chain.

    :param n: number of links, 2..MAX_LINKS.
    :param kind: 'floating', 'wheeled' or 'viscous'.
    :param lengths: link lengths (default 1 each; viscous 1/N each, total length 1).
    :param masses: link masses (default 1 each; not for viscous chains).
    :param frame: one of :data:`FRAMES`.
    :param wheels: 1-based links carrying a wheel set (wheeled only).
    :param system_id: the id (default ``<kind>_chain<N>``).
    :raises ModelError: bad arguments, or more wheel sets than the fiber allows.
    """
    if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= MAX_LINKS:
        raise ModelError(f'--links must be an integer from 2 to {MAX_LINKS}, got {n!r}.')
    if kind not in KINDS:
        raise ModelError(f'--kind must be one of {", ".join(KINDS)}, got {kind!r}.')
    if frame not in FRAMES:
        raise ModelError(f'--frame must be one of {", ".join(FRAMES)}, got {frame!r}.')
    lens = _check_values('lengths', lengths, n) or [1.0 / n if kind == 'viscous' else 1.0] * n
    if kind == 'viscous' and masses is not None:
        raise ModelError('--masses does not apply to a viscous chain (no inertia).')
    mass = _check_values('masses', masses, n) or [1.0] * n
    if kind != 'wheeled' and wheels is not None:
        raise ModelError('--wheels applies to --kind wheeled only.')
    wheel_links: tuple[int, ...] = ()
    if kind == 'wheeled':
        wheel_links = tuple(wheels) if wheels is not None else default_wheels(n)
        if len(set(wheel_links)) != len(wheel_links) or any(
                not 1 <= w <= n for w in wheel_links):
            raise ModelError(f'--wheels must be distinct links from 1 to {n}, got '
                             f'{list(wheel_links)!r}.')
        if len(wheel_links) > FIBER_WHEEL_LIMIT:
            raise ModelError(f'{len(wheel_links)} wheel sets give more independent no-slip '
                             'constraints than the fiber has dimensions: they would constrain '
                             f'the shape itself; the fiber SE(2) allows at most '
                             f'{FIBER_WHEEL_LIMIT} wheel sets.')
        wheel_links = tuple(sorted(wheel_links))
    sid = system_id or f'{kind}_chain{n}'
    k = {'head': n, 'tail': 1}.get(frame, (n + 1) // 2)
    lines = [f'# Generated by gaitplan new chain --links {n} --kind {kind} --frame {frame}.',
             '# Links 1..N from tail to head; alpha_i = theta_{i+1} - theta_i. Edit freely,',
             '# then check the file with: gaitplan derive FILE',
             f'id: {sid}',
             f'title: {kind.capitalize()} {n}-link chain',
             "section: ''", 'group: SE(2)',
             f'base: [{", ".join(f"alpha{i}" for i in range(1, n))}]', 'parameters:']
    for j in range(1, n + 1):
        lines.append(f'  - {{name: l{j}, default: {_num(lens[j - 1])}, unit: m, '
                     f"meaning: 'length of link {j}'}}")
    if kind == 'viscous':
        lines.append("  - {name: c, default: 1.0, unit: N s/m^2, meaning: 'longitudinal drag "
                     "per unit length'}")
        lines.append("  - {name: drag_ratio, default: 2.0, meaning: 'lateral over longitudinal "
                     "drag'}")
    else:
        for j in range(1, n + 1):
            lines.append(f'  - {{name: m{j}, default: {_num(mass[j - 1])}, unit: kg, '
                         f"meaning: 'mass of link {j} (a uniform rod)'}}")
    lines.append(f'define:   # angles of the links relative to link {k}, then their centres')
    for j in range(1, n + 1):
        if j == k:
            phi = '0'
        elif j > k:
            phi = ' + '.join(f'alpha{i}' for i in range(k, j))
        else:
            phi = '-(' + ' + '.join(f'alpha{i}' for i in range(j, k)) + ')'
        lines.append(f'  phi{j}: {phi}')
    lines += [f'  px{k}: 0', f'  py{k}: 0']
    for j in range(k + 1, n + 1):  # walk towards the head
        prev = j - 1
        lines.append(f'  px{j}: px{prev} + l{prev}/2*cos(phi{prev}) + l{j}/2*cos(phi{j})')
        lines.append(f'  py{j}: py{prev} + l{prev}/2*sin(phi{prev}) + l{j}/2*sin(phi{j})')
    for j in range(k - 1, 0, -1):  # and towards the tail
        nxt = j + 1
        lines.append(f'  px{j}: px{nxt} - l{nxt}/2*cos(phi{nxt}) - l{j}/2*cos(phi{j})')
        lines.append(f'  py{j}: py{nxt} - l{nxt}/2*sin(phi{nxt}) - l{j}/2*sin(phi{j})')
    if frame == 'centre-of-mass':
        weight = ('l' if kind == 'viscous' else 'm')
        total = ' + '.join(f'{weight}{j}' for j in range(1, n + 1))
        for axis in ('x', 'y'):
            num = ' + '.join(f'{weight}{j}*p{axis}{j}' for j in range(1, n + 1))
            lines.append(f'  g{axis}: ({num})/({total})')
        pos = {j: (f'px{j} - gx', f'py{j} - gy') for j in range(1, n + 1)}
    else:
        pos = {j: (f'px{j}', f'py{j}') for j in range(1, n + 1)}
    if kind == 'viscous':
        lines.append('drag:')
        for j in range(1, n + 1):
            lines.append(f'  - {{name: link{j}, length: l{j}, position: [{pos[j][0]}, '
                         f'{pos[j][1]}], orientation: phi{j}, c: c, drag_ratio: drag_ratio}}')
    else:
        lines.append('bodies:')
        for j in range(1, n + 1):
            lines.append(f'  - {{name: link{j}, mass: m{j}, inertia: m{j}*l{j}^2/12, '
                         f'position: [{pos[j][0]}, {pos[j][1]}], orientation: phi{j}}}')
    if wheel_links:
        lines.append('wheels:   # a passive wheel set at the link centre, rolling along it')
        for j in wheel_links:
            lines.append(f'  - {{name: wheel{j}, point: [{pos[j][0]}, {pos[j][1]}], '
                         f'direction: phi{j}}}')
    limit = '[-11*pi/12, 11*pi/12]'
    lines.append(f'joint_limits: [{", ".join([limit] * (n - 1))}]')
    lines.append(f"notes: 'Generated {kind} chain; frame {frame} (reference link {k}).'")
    return '\n'.join(lines) + '\n'
