"""
Momentum evolution (eq. 5.4) and the scaled momentum (eqs. 5.7-5.9), for l - k = 1.

Derivation (independent of the printed momentum equations).  The reduced
Lagrange-d'Alembert equations of a left-invariant system with left-invariant constraints and
forces on the base only are, in body coordinates, ``d/dt mu = ad*_xi mu + omega_xi^T lambda``
with ``mu = dl/dxi = I xi + IA r_dot`` and ``<ad*_xi mu, eta> = <mu, [xi, eta]>`` (the
Euler-Poincare-d'Alembert equations).  With ``Omega omega_xi^T = 0`` the multipliers drop out
of ``p = Omega mu``::

    p_dot = (dOmega/dr . r_dot) mu + mu . [xi, Omega^T]

and substituting ``xi = -A r_dot + Gamma p`` gives the quadratic form
``p_dot = r_dot^T sigma_rr r_dot + (sigma_rp . r_dot) p + sigma_pp p^2`` (eq. 5.4).  It is
derived with the *regular* momentum row ``Omega_regular`` (no normalisation singularities),
then converted to the description's normalisation ``Omega = k Omega_regular``:
``sigma_rr = k sigma_rr_c``, ``sigma_rp = sigma_rp_c + d ln k/dr``, ``f = f_c / k``.

The integrating factor f_c (``d ln f_c/dr = -sigma_rp_c``) is found by, in order:
(1) the candidate ``f_c = (Omega_regular I Omega_regular^T)^(-1/2)`` (the momentum of the
unit row in the metric of I), accepted only if it satisfies the defining equation at random
shapes and parameters near the defaults to 1e-9; (2) ``sympy.integrate`` of the components
(1-D base or a gradient field), also checked numerically.  If neither works (sigma_rp is not
a gradient), the candidate is kept and the residual ``c = sigma_rp_c + d ln f_c/dr`` is
returned: ``rho_dot = r_dot^T Sigma r_dot + (c . r_dot) rho`` is then exact.  Whether c
vanishes can depend on the parameters (the compiled model checks it for its values).
``rho = f p``, ``Sigma = f sigma_rr`` and ``Gamma_bar = Gamma / f`` do not depend on the
normalisation except by a constant factor.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import sympy as sp

from gait_mechanics.errors import ModelError
from gait_mechanics.lie import group_by_name
from gait_mechanics.reduction.core import ReducedModel
from gait_mechanics.reduction.kinematics import tidy

__all__ = ['momentum_equation', 'scaled_momentum']

_TOL = 1e-9


def _structure_constants(group: str) -> np.ndarray:
    return np.rint(group_by_name(group).structure_constants).astype(int)


def momentum_equation(model: ReducedModel) -> tuple[sp.Matrix, sp.Matrix, sp.Expr]:
    """
    Return ``(sigma_rr_c, sigma_rp_c, sigma_pp_c)`` for the regular row ``Omega_regular``.

    ``sigma_rr_c`` is (m, m) symmetric, ``sigma_rp_c`` (m, 1), ``sigma_pp_c`` a scalar, all
    with the denominator ``A_den**2``.
    """
    lfib, m = model.l, model.m
    r = model.base
    rd = sp.symbols(f'_rdot0:{m}', real=True)
    p = sp.Symbol('_p', real=True)
    d = model.A_den
    N, q = model.A_num, model.Gamma_num[:, 0]
    Om = model.Omega_regular
    X = -N * sp.Matrix(rd) + q * p                # d * xi
    U = model.I * X + d * model.IA * sp.Matrix(rd)  # d * mu
    Om_dot = sp.zeros(1, lfib)
    for j in range(m):
        Om_dot += sp.diff(Om, r[j]) * rd[j]
    C = _structure_constants(model.description.group)
    bracket = sp.zeros(lfib, 1)
    for a in range(lfib):
        for b in range(lfib):
            for c in range(lfib):
                if C[a, b, c]:
                    bracket[a] += int(C[a, b, c]) * X[b] * Om[c]
    P = d * (Om_dot * U)[0, 0] + (U.T * bracket)[0, 0]    # d**2 * p_dot
    den = d ** 2
    sig_rr = sp.zeros(m, m)
    for j in range(m):
        dj = sp.diff(P, rd[j])
        for k in range(j, m):
            val = sp.diff(dj, rd[k]) / 2  # P holds 2 sigma_jk r_j r_k (j != k)
            sig_rr[j, k] = val / den
            sig_rr[k, j] = val / den
    sig_rp = sp.Matrix([sp.diff(P, rd[j], p) / den for j in range(m)])
    sig_pp = (sp.diff(P, p, 2) / 2) / den
    return sig_rr, sig_rp, sig_pp


def _random_points(model: ReducedModel, count: int, seed: int) -> list[dict[sp.Symbol, float]]:
    rng = np.random.default_rng(seed)
    desc = model.description
    pts = []
    for _ in range(count):
        vals = {s: float(rng.uniform(-np.pi, np.pi)) for s in model.base}
        for prm in desc.parameters:
            vals[prm.symbol] = prm.default * float(rng.uniform(0.7, 1.4))
        pts.append(vals)
    return pts


def _check_factor(model: ReducedModel, log_f: sp.Expr, sig_rp: sp.Matrix) -> bool:
    """Return True if ``d log_f / dr + sigma_rp = 0`` at random non-singular points."""
    syms = model.base + model.parameters
    grads = [sp.diff(log_f, ri) for ri in model.base]
    fn_g = sp.lambdify(syms, grads, 'numpy')
    fn_s = sp.lambdify(syms, list(sig_rp), 'numpy')
    fn_d = sp.lambdify(syms, model.A_den, 'numpy')
    checked = 0
    for pt in _random_points(model, 12, 7):
        args = [pt[s] for s in syms]
        with np.errstate(all='ignore'):
            if abs(complex(fn_d(*args))) < 1e-6:
                continue
            g = np.asarray(fn_g(*args), dtype=complex)
            s = np.asarray(fn_s(*args), dtype=complex)
        if not (np.all(np.isfinite(g)) and np.all(np.isfinite(s))):
            continue
        if np.max(np.abs(g + s)) > _TOL * max(1.0, np.max(np.abs(s))):
            return False
        checked += 1
    return checked >= 6


def _integrate_factor(model: ReducedModel,
                      sig_rp: sp.Matrix) -> tuple[sp.Expr, sp.Matrix, str, bool]:
    """
    Return ``(f_c, grad ln f_c, method, exact)`` for the regular momentum row.

    ``exact`` is True when ``d ln f_c/dr = -sigma_rp_c`` holds at random shapes and at
    parameters near the defaults (parameters whose default is 0 stay 0).  Otherwise the
    unit-row candidate is returned with ``exact = False``: rho = f_c p is still a valid
    variable, and its equation keeps the residual ``(sigma_rp_c + grad ln f_c) . r_dot rho``.
    """
    q = tidy((model.Omega_regular * model.I * model.Omega_regular.T)[0, 0])
    # Positive parameters let sqrt pull out squared lengths and masses.
    pos = {p.symbol: sp.Symbol(p.name, positive=True)
           for p in model.description.parameters if p.positive}
    back = {v: k for k, v in pos.items()}
    candidate = (1 / sp.sqrt(q.subs(pos))).subs(back)
    cand_grad = sp.Matrix([-sp.diff(q, ri) / (2 * q) for ri in model.base])
    if _check_factor(model, sp.log(q) * sp.Rational(-1, 2), sig_rp):
        return (candidate, cand_grad, 'unit momentum row: f_c = (Omega I Omega^T)^(-1/2)',
                True)
    total = sp.Integer(0)
    remaining = [-sp.cancel(s) for s in sig_rp]
    ok = True
    for j, rj in enumerate(model.base):
        comp = sp.cancel(remaining[j] - sp.diff(total, rj))
        if comp.has(*model.base[:j]) or sp.count_ops(comp) > 300:
            ok = False
            break
        part = sp.integrate(comp, rj)
        if part.has(sp.Integral):
            ok = False
            break
        total = total + part
    if ok and _check_factor(model, total, sig_rp):
        return (sp.exp(total), sp.Matrix([sp.diff(total, ri) for ri in model.base]),
                'sympy.integrate of -sigma_rp', True)
    return (candidate, cand_grad, 'unit momentum row, not an integrating factor (sigma_rp is '
            'not a gradient): residual term kept', False)


def scaled_momentum(model: ReducedModel, sig_rr_c: sp.Matrix, sig_rp_c: sp.Matrix,
                    sig_pp_c: sp.Expr) -> ReducedModel:
    """
    Return ``model`` completed with sigma, f, Sigma and Gamma_bar (eqs. 5.4, 5.7-5.9).

    :raises ModelError: if sigma_pp does not vanish (eq. 5.6 assumes it does).
    """
    syms = model.base + model.parameters
    fn_pp = sp.lambdify(syms, sig_pp_c, 'numpy')
    fn_den = sp.lambdify(syms, model.A_den, 'numpy')
    for pt in _random_points(model, 6, 3):
        args = [pt[s] for s in syms]
        with np.errstate(all='ignore'):
            scale = abs(float(fn_den(*args))) ** 2
            val = abs(float(fn_pp(*args))) * scale
        if np.isfinite(val) and val > 1e-9 * max(1.0, scale):
            raise ModelError(f'system {model.description.id}: the momentum equation has a '
                             'p^2 term (sigma_pp != 0); eq. 5.6 does not apply.')
    k = model.momentum_factor
    log_k_grad = sp.Matrix([sp.cancel(sp.diff(k, ri) / k) for ri in model.base])
    sigma_rr = (k * sig_rr_c)
    sigma_rp = sig_rp_c + log_k_grad
    notes = list(model.notes)
    f_c, grad_log_f, method, exact = _integrate_factor(model, sig_rp_c)
    if not exact:
        notes.append('rho_dot = r_dot^T Sigma r_dot + (c . r_dot) rho with the residual c = '
                     'sigma_rp + d ln f/dr (eq. 5.8 needs c = 0).')
    Sigma = (f_c * sig_rr_c)
    Gamma_bar = model.Gamma_num / (model.A_den * f_c)
    residual = sig_rp_c + grad_log_f
    return replace(model, sigma_rr=sigma_rr, sigma_rp=sigma_rp, sigma_pp=sp.Integer(0),
                   f=f_c / k, f_method=method, f_exact=exact, Sigma=Sigma,
                   Gamma_bar=Gamma_bar[:, 0], momentum_residual=residual, notes=tuple(notes))
