"""
The reduction pipeline: from a description to the reduced equations (Chapters 3-5).

:func:`reduce` goes through these steps:

1. reduced mass matrix ``M~ = [[I, IA], [IA^T, m]]`` at g = e (eq. 3.18);
2. reduced constraints ``omega_xi xi + omega_r r_dot = 0`` (eq. 4.5);
3. classification (Table 4.1) with k = generic rank of omega_xi, l, m;
4. the connection: purely mechanical ``A = I^-1 IA`` (eq. 4.11), principally kinematic
   ``A = omega_xi^-1 omega_r`` (eq. 4.9), mixed ``xi = -A r_dot + Gamma p`` with
   ``S = [omega_xi; Omega I]``, ``S^-1 = [P | Q]``, ``A = P omega_r + Q Omega IA``,
   ``Gamma = Q`` (eq. 4.7);
5. the momentum evolution (eq. 5.4) by projecting the reduced Lagrange-d'Alembert
   (Euler-Poincare) equations ``d/dt mu = ad*_xi mu + omega_xi^T lambda``,
   ``mu = I xi + IA r_dot``, onto Omega: ``p_dot = Omega_dot mu + mu . [xi, Omega^T]``
   (``Omega omega_xi^T = 0`` removes the multipliers), then substituting the reconstruction;
6. the integrating factor f (``d ln f/dr = -sigma_rp``), ``rho = f p``,
   ``Sigma = f sigma_rr`` and ``Gamma_bar = Gamma / f`` (eqs. 5.7-5.9) (:mod:`.momentum`);
7. height functions (eq. 6.6 and all F^i_jk for m > 2) and gamma functions (Gamma_bar^i).

Rational objects are kept as a numerator and a denominator (the determinant whose zero set
is the singular set): nothing is divided through where the reduction is invalid.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import functools
import itertools

import numpy as np
import sympy as sp

from gait_mechanics.description import SystemDescription
from gait_mechanics.errors import ModelError
from gait_mechanics.reduction.kinematics import (
    constraint_rows, fiber_dim, reduced_mass_matrix, resistance_matrix, tidy)


def _expand(expr: sp.Expr) -> sp.Expr:
    """Expand small expressions (no trigsimp: the connection's entries can be large)."""
    return tidy(expr, trig=False)


__all__ = ['SYSTEM_TYPES', 'ReducedModel', 'base_pairs', 'reduce']

#: The system types of Table 4.1, in the suite's spelling.
SYSTEM_TYPES: tuple[str, ...] = (
    'purely_mechanical', 'principally_kinematic', 'mixed', 'purely_dynamic', 'viscous')


def base_pairs(m: int) -> tuple[tuple[int, int], ...]:
    """Return the index pairs (j, k), j < k, of the height-function components."""
    return tuple(itertools.combinations(range(m), 2))


@dataclass(frozen=True)
class ReducedModel:
    """
    The symbolic reduced equations of one system (all sympy, base and parameter symbols).

    Shapes: I (l, l), IA (l, m), m_matrix (m, m), omega_xi (k0, l), omega_r (k0, m) with k0
    the number of wheels; A (l, m); Gamma (l, l-k) or None; sigma_rr (m, m), sigma_rp (m,),
    sigma_pp (scalar) for l - k = 1 or None; f, Sigma (m, m), Gamma_bar (l,) likewise;
    height (l, npairs) with the pairs of :func:`base_pairs`; gamma = Gamma_bar.

    ``A_num / A_den`` is A with its denominator kept apart (``A_den`` is det I, det
    omega_xi or det S); ``singular_matrix`` is the matrix whose determinant vanishes on the
    singular set (I, omega_xi or S).
    """

    description: SystemDescription
    system_type: str
    l: int  # noqa: E741 (the thesis name of the fiber dimension)
    m: int
    k: int
    base: tuple[sp.Symbol, ...]
    parameters: tuple[sp.Symbol, ...]
    mass_matrix: sp.Matrix
    I: sp.Matrix  # noqa: E741 (the thesis name of the locked inertia)
    IA: sp.Matrix
    m_matrix: sp.Matrix
    omega_xi: sp.Matrix
    omega_r: sp.Matrix
    A_num: sp.Matrix
    A_den: sp.Expr
    singular_matrix: sp.Matrix
    #: det S in a factored form, ``(-1)**(l-1) g (Omega_regular I Omega_regular^T)``, equal to
    #: A_den but accurate near the zeros of Omega_regular (used by the compiled evaluators).
    A_den_factored: sp.Expr | None = None
    Omega: sp.Matrix | None = None
    Omega_regular: sp.Matrix | None = None
    momentum_factor: sp.Expr | None = None
    Gamma_num: sp.Matrix | None = None
    sigma_rr: sp.Matrix | None = None
    sigma_rp: sp.Matrix | None = None
    sigma_pp: sp.Expr | None = None
    f: sp.Expr | None = None
    f_method: str = ''
    #: True if f is an integrating factor at parameters near the defaults (c = 0).
    f_exact: bool = False
    #: c = sigma_rp + d ln f/dr (m, 1): rho_dot = r_dot^T Sigma r_dot + (c . r_dot) rho.
    momentum_residual: sp.Matrix | None = None
    Sigma: sp.Matrix | None = None
    Gamma_bar: sp.Matrix | None = None
    #: Viscous systems: ``metric_num / A_den`` is the dissipation metric M(r) (m, m),
    #: ``power = r_dot^T M r_dot`` along xi = -A r_dot.
    metric_num: sp.Matrix | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def has_momentum(self) -> bool:
        """Return True when there is a nonholonomic momentum (l - k > 0, not mechanical)."""
        return self.l - self.k > 0 and self.system_type not in ('purely_mechanical', 'viscous')

    @property
    def A(self) -> sp.Matrix:
        """Return the local (mixed) connection, shape (l, m) (eqs. 4.7, 4.9, 4.11)."""
        return self.A_num / self.A_den

    @property
    def metric(self) -> sp.Matrix | None:
        """Return the dissipation metric M(r) of a viscous system (m, m), or None."""
        return None if self.metric_num is None else self.metric_num / self.A_den

    @property
    def Gamma(self) -> sp.Matrix | None:
        """Return the momentum coefficient of eq. 4.7 (l, l-k), description's Omega, or None."""
        if self.Gamma_num is None:
            return None
        factor = self.momentum_factor if self.momentum_factor is not None else 1
        return self.Gamma_num / (self.A_den * factor)

    def height_num(self) -> tuple[sp.Matrix, sp.Expr]:
        """
        Return ``(H, A_den**2)`` with the height functions ``F = H / A_den**2`` (eq. 6.6).

        Column c of H is the pair ``(j, k) = base_pairs(m)[c]``:
        ``F^i_jk = dA^i_k/dr_j - dA^i_j/dr_k``. Derived once per model (the trigonometric
        tidying takes about a second for the kinematic snake).
        """
        return self._height_parts

    @functools.cached_property
    def _height_parts(self) -> tuple[sp.Matrix, sp.Expr]:
        N, d = self.A_num, self.A_den
        r = self.base
        dd = [sp.diff(d, ri) for ri in r]
        pairs = base_pairs(self.m)
        H = sp.zeros(self.l, len(pairs))
        for c, (j, k) in enumerate(pairs):
            for i in range(self.l):
                if N[i, j] == 0 and N[i, k] == 0:
                    continue
                raw = ((sp.diff(N[i, k], r[j]) - sp.diff(N[i, j], r[k])) * d
                       - (N[i, k] * dd[j] - N[i, j] * dd[k]))
                tidied = tidy(raw)  # keep the smaller form (trigsimp may collapse it)
                H[i, c] = tidied if sp.count_ops(tidied) < sp.count_ops(raw) else raw
        return H, d ** 2

    @property
    def height(self) -> sp.Matrix:
        """Return the height functions (l, npairs) as one matrix (eq. 6.6)."""
        H, den = self.height_num()
        return H / den

    @property
    def gamma(self) -> sp.Matrix | None:
        """Return the gamma functions (the components of Gamma_bar, eq. 6.3), or None."""
        return self.Gamma_bar


def _generic_rank(mat: sp.Matrix, symbols: tuple[sp.Symbol, ...], samples: int = 4) -> int:
    """Return the rank of ``mat`` at random values of ``symbols`` (max over samples)."""
    if mat.rows == 0:
        return 0
    rng = np.random.default_rng(12345)
    fn = sp.lambdify(symbols, mat, 'numpy')
    best = 0
    for _ in range(samples):
        vals = rng.uniform(0.3, 1.7, len(symbols))
        arr = np.asarray(fn(*vals), dtype=float)
        best = max(best, int(np.linalg.matrix_rank(arr, tol=1e-9 * max(1.0, np.abs(arr).max()))))
    return best


def _cofactor_row(W: sp.Matrix) -> sp.Matrix:
    """Return ``Omega_j = det[e_j; W]`` for a (l-1) x l matrix W (generalized cross product)."""
    lfib = W.cols
    out = []
    for j in range(lfib):
        e = sp.zeros(1, lfib)
        e[0, j] = 1
        out.append(sp.expand(sp.Matrix.vstack(e, W).det(method='berkowitz')))
    return sp.Matrix([out])


def _strip_common_factor(row: sp.Matrix) -> tuple[sp.Matrix, sp.Expr]:
    """Return ``(row / g, g)`` with g the polynomial gcd of the entries (1 if none)."""
    entries = [e for e in row if e != 0]
    if not entries:
        return row, sp.Integer(1)
    try:
        g = sp.gcd_list(entries)
    except (sp.PolynomialError, sp.GeneratorsNeeded, TypeError, ValueError):
        return row, sp.Integer(1)
    if g == 0 or not g.free_symbols:
        return row, sp.Integer(1)
    return row.applyfunc(lambda e: sp.cancel(e / g)), g


def _classify(desc: SystemDescription, k: int, lfib: int, m: int) -> str:
    if not desc.wheels or k == 0:
        return 'purely_mechanical'
    if k == lfib:
        return 'principally_kinematic'
    return 'purely_dynamic' if m == 1 else 'mixed'


def reduce(description: SystemDescription) -> ReducedModel:
    """
    Derive the reduced equations of ``description`` (symbolic; see the module docstring).

    :param description: the system.
    :returns: the :class:`ReducedModel`.
    :raises ModelError: if the constraints are redundant or the momentum equation has a
        quadratic momentum term (which eq. 5.6 excludes).
    """
    from gait_mechanics.reduction.momentum import momentum_equation, scaled_momentum

    desc = description
    lfib, m = fiber_dim(desc.group), len(desc.base)
    params = tuple(p.symbol for p in desc.parameters)
    symbols = desc.base + params
    if desc.viscous:
        return _reduce_viscous(desc, lfib, m, params)
    M = reduced_mass_matrix(desc)
    I, IA, mm = M[:lfib, :lfib], M[:lfib, lfib:], M[lfib:, lfib:]  # noqa: E741
    w_xi, w_r = constraint_rows(desc)
    k = _generic_rank(w_xi, symbols)
    if w_xi.rows > k:
        raise ModelError(f'system {desc.id}: {w_xi.rows} wheel constraints have generic rank '
                         f'{k}; remove the redundant wheels.')
    system_type = _classify(desc, k, lfib, m)
    notes: list[str] = []
    common: dict[str, object] = {
        'description': desc, 'system_type': system_type, 'l': lfib, 'm': m, 'k': k,
        'base': desc.base, 'parameters': params, 'mass_matrix': M, 'I': I, 'IA': IA,
        'm_matrix': mm, 'omega_xi': w_xi, 'omega_r': w_r}
    if system_type == 'purely_mechanical':
        den = tidy(I.det(method='berkowitz'))
        num = (I.adjugate(method='berkowitz') * IA).applyfunc(_expand)
        return ReducedModel(**common, A_num=num, A_den=den, singular_matrix=I,
                            notes=('zero momentum assumed: xi = -A r_dot (eq. 4.11)',))
    if system_type == 'principally_kinematic':
        den = tidy(w_xi.det(method='berkowitz'))
        num = (w_xi.adjugate(method='berkowitz') * w_r).applyfunc(_expand)
        return ReducedModel(**common, A_num=num, A_den=den, singular_matrix=w_xi)
    # Mixed / purely dynamic: S = [omega_xi; Omega I] with the regular Omega row(s).
    if lfib - k == 1:
        omega_c = _cofactor_row(w_xi)
        omega_reg, g = _strip_common_factor(omega_c)
        omega_reg = omega_reg.applyfunc(tidy)
        scaling = desc.momentum_scaling
        if scaling is None:
            factor = g
        elif isinstance(scaling, tuple):
            if len(scaling) != lfib:
                raise ModelError(f'system {desc.id}: momentum_scaling needs {lfib} weights, '
                                 f'got {len(scaling)}.')
            factor = 1 / (sp.Matrix([scaling]).dot(omega_reg))
        else:
            factor = scaling * g
        factor = sp.cancel(sp.together(factor))
        omega_thesis = (factor * omega_reg).applyfunc(sp.cancel)
    else:
        basis = w_xi.nullspace()
        omega_reg = sp.Matrix.vstack(*[v.T for v in basis]).applyfunc(sp.cancel)
        factor = None
        omega_thesis = omega_reg
        notes.append('l - k > 1: Omega from sympy nullspace; no integrating factor (eq. 5.6 '
                     'covers l - k = 1).')
    S = sp.Matrix.vstack(w_xi, (omega_reg * I).applyfunc(tidy))
    den = _expand(S.det(method='berkowitz'))
    adj = S.adjugate(method='berkowitz')
    P, Q = adj[:, :k], adj[:, k:]
    num = (P * w_r + Q * (omega_reg * IA)).applyfunc(_expand)
    q_num = Q.applyfunc(_expand)
    den_factored = None
    if lfib - k == 1:
        quad = sum(omega_reg[i] * I[i, j] * omega_reg[j]
                   for i in range(lfib) for j in range(lfib) if I[i, j] != 0)
        den_factored = (-1) ** (lfib - 1) * g * quad
    model = ReducedModel(**common, A_num=num, A_den=den, singular_matrix=S,
                         A_den_factored=den_factored, Omega=omega_thesis,
                         Omega_regular=omega_reg, momentum_factor=factor, Gamma_num=q_num,
                         notes=tuple(notes))
    if lfib - k != 1:
        return model
    sig_rr_c, sig_rp_c, sig_pp_c = momentum_equation(model)
    return scaled_momentum(model, sig_rr_c, sig_rp_c, sig_pp_c)


def _reduce_viscous(desc: SystemDescription, lfib: int, m: int,
                    params: tuple[sp.Symbol, ...]) -> ReducedModel:
    """
    Reduce a drag-dominated system: the total drag force and torque vanish.

    With the resistance matrix ``D~ = [[I_d, IA_d], [IA_d^T, m_d]]`` (:func:`resistance_matrix`)
    the balance is ``I_d xi + IA_d r_dot = 0``, so ``xi = -A r_dot`` with ``A = I_d^-1 IA_d``
    (the form of eq. 4.11 with drag in place of inertia, and no momentum); the dissipation
    metric is the Schur complement ``M = m_d - IA_d^T I_d^-1 IA_d``.
    """
    D = resistance_matrix(desc)
    I, IA, mm = D[:lfib, :lfib], D[:lfib, lfib:], D[lfib:, lfib:]  # noqa: E741
    if _generic_rank(I, desc.base + params) < lfib:
        raise ModelError(f'system {desc.id}: the drag links do not resist every fiber motion '
                         '(the force-torque balance is singular at every shape).')
    den = tidy(I.det(method='berkowitz'))
    adj = I.adjugate(method='berkowitz')
    num = (adj * IA).applyfunc(_expand)
    metric_num = (mm * den - IA.T * num).applyfunc(_expand)
    w_xi, w_r = sp.zeros(0, lfib), sp.zeros(0, m)
    return ReducedModel(
        description=desc, system_type='viscous', l=lfib, m=m, k=0, base=desc.base,
        parameters=params, mass_matrix=D, I=I, IA=IA, m_matrix=mm, omega_xi=w_xi,
        omega_r=w_r, A_num=num, A_den=den, singular_matrix=I, metric_num=metric_num,
        notes=('viscous: total drag force and torque vanish, xi = -A r_dot (resistive force '
               'theory); mass_matrix is the resistance matrix',))
