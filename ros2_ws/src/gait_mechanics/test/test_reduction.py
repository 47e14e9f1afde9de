"""
The reduction pipeline against independent routes.

- the floating snake's printed I, IA, m, A and F3 (Section 7.1.1, erratum 2), symbolically;
- the classification of every catalog system as the dissertation states it (Ch. 7, 9);
- the reconstruction satisfies the wheel constraints (or zero momentum) for every system;
- height functions against central finite differences of the compiled A;
- the integrating factor against d ln f/dr = -sigma_rp (finite differences);
- the normalisation-free quantities (A, Gamma_bar Sigma) do not depend on Omega's scaling;
- the singular sets the dissertation and the errata state.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sp

from gait_mechanics.catalog import SYSTEM_IDS, available_system_ids
from gait_mechanics.description import symbol
from gait_mechanics.reduction import reduce
from gait_mechanics.reduction.momentum import momentum_equation

PRESENT = set(available_system_ids())


def _need(system_id: str) -> None:
    if system_id not in PRESENT:
        pytest.skip(f'catalog module gait_mechanics/catalog/{system_id}.py not present yet')


def _regular_shapes(model, rng: np.random.Generator, count: int) -> list[np.ndarray]:
    out = []
    while len(out) < count:
        r = rng.uniform(-np.pi, np.pi, model.m)
        if abs(float(model.singular_value(r))) > 1e-2:
            out.append(r)
    return out


# -- printed closed forms of the floating snake (7.1.1) ------------------------------------
def test_floating_snake_printed_forms(derived) -> None:
    R = derived('floating_snake')
    a1, a2, m, ell = symbol('alpha1'), symbol('alpha2'), symbol('m'), symbol('l')
    c1, c2, c12 = sp.cos(a1), sp.cos(a2), sp.cos(a1 - a2)
    D = 19 + 6 * c1 + 2 * c12 + 6 * c2
    I_printed = sp.diag(3 * m, 3 * m, ell ** 2 * m * D / 3)
    IA_printed = sp.Matrix([[0, 0], [0, 0], [ell ** 2 * m * (5 + 3 * c1 + c12) / 3,
                                             ell ** 2 * m * (5 + c12 + 3 * c2) / 3]])
    m_printed = sp.Matrix([[5, c12], [c12, 5]]) * ell ** 2 * m / 3
    A_printed = sp.Matrix([[0, 0], [0, 0], [(5 + 3 * c1 + c12) / D, (5 + c12 + 3 * c2) / D]])
    F3_printed = 24 * (sp.sin(a1) - sp.sin(a2)) / D ** 2
    for derived_value, printed in ((R.I, I_printed), (R.IA, IA_printed),
                                   (R.m_matrix, m_printed), (R.A, A_printed)):
        diff = (derived_value - printed).applyfunc(lambda e: sp.simplify(sp.expand_trig(e)))
        assert diff == sp.zeros(*printed.shape)
    assert R.height[0, 0] == 0 and R.height[1, 0] == 0
    assert sp.simplify(sp.expand_trig(R.height[2, 0] - F3_printed)) == 0
    assert R.system_type == 'purely_mechanical' and R.Gamma is None


# -- classification (Table 4.1 as the dissertation applies it) ----------------------------
EXPECTED_TYPES = {
    # id: (type, fiber, l, m, k) as stated in Sections 7.1-7.4 and 9.1.
    'floating_snake': ('purely_mechanical', 'SE(2)', 3, 2, 0),
    'rr_pivot': ('purely_mechanical', 'SO(3)', 3, 2, 0),
    'pivoting_snake': ('purely_mechanical', 'SO(2)', 1, 2, 0),
    'kinematic_snake': ('principally_kinematic', 'SE(2)', 3, 2, 3),
    'trikke': ('purely_dynamic', 'SE(2)', 3, 1, 2),
    'snakeboard': ('mixed', 'SE(2)', 3, 2, 2),
    'vi_snakeboard': ('mixed', 'SE(2)', 3, 2, 2),
    'four_link_snake': ('purely_mechanical', 'SE(2)', 3, 3, 0),
    'purcell_swimmer': ('viscous', 'SE(2)', 3, 2, 0),
}


@pytest.mark.parametrize('system_id', SYSTEM_IDS)
def test_classification(system_id, model_of) -> None:
    _need(system_id)
    model = model_of(system_id)
    kind, fiber, lfib, m, k = EXPECTED_TYPES[system_id]
    assert (model.system_type, model.group.name, model.l, model.m, model.k) == \
        (kind, fiber, lfib, m, k)
    assert model.has_momentum == (kind in ('mixed', 'purely_dynamic'))


# -- reconstruction satisfies the constraints ----------------------------------------------
@pytest.mark.parametrize('system_id', SYSTEM_IDS)
def test_reconstruction_satisfies_constraints(system_id, model_of) -> None:
    _need(system_id)
    model = model_of(system_id)
    rng = np.random.default_rng(11)
    for r in _regular_shapes(model, rng, 20):
        rd = rng.uniform(-2, 2, model.m)
        A = model.A(r)
        xi = -A @ rd
        if model.Gamma(r) is not None:
            p = rng.uniform(-2, 2, model.l - model.k)
            xi = xi + model.Gamma(r) @ p
        if model.k:
            w_xi, w_r = model.constraints(r)
            residual = w_xi @ xi + w_r @ rd
            scale = np.abs(w_xi).max() * np.abs(xi).max() + np.abs(w_r).max() * np.abs(rd).max()
            assert np.abs(residual).max() <= 1e-12 * max(scale, 1.0)
        if model.system_type == 'purely_mechanical':
            # Zero momentum (started at rest): dl/dxi = I xi + IA r_dot = 0 (eq. 4.11).
            Mt = model.mass_matrix(r)
            mu = Mt[:model.l, :model.l] @ xi + Mt[:model.l, model.l:] @ rd
            assert np.abs(mu).max() <= 1e-12 * max(np.abs(Mt).max() * np.abs(rd).max(), 1.0)
        if model.has_momentum and model.Gamma_bar(r) is not None:
            rho = rng.uniform(-1, 1)
            xi_rho = model.reconstruct(r, rd, rho)
            w_xi, w_r = model.constraints(r)
            assert np.allclose(w_xi @ xi_rho + w_r @ rd, 0.0, atol=1e-12 * 10)


# -- height functions vs finite differences of the compiled A ------------------------------
@pytest.mark.parametrize('system_id', SYSTEM_IDS)
def test_height_functions_match_finite_differences(system_id, model_of) -> None:
    _need(system_id)
    model = model_of(system_id)
    if model.m < 2:
        assert model.height(np.zeros(model.m) + 1.0) is None
        return
    rng = np.random.default_rng(12)
    h = 1e-5
    pairs = [(j, k) for j in range(model.m) for k in range(j + 1, model.m)]
    for r in _regular_shapes(model, rng, 8):
        dA = []
        for j in range(model.m):
            e = np.zeros(model.m)
            e[j] = h
            dA.append((model.A(r + e) - model.A(r - e)) / (2 * h))
        fd = np.stack([dA[j][:, k] - dA[k][:, j] for j, k in pairs], axis=1)
        F = model.height(r)
        F = F[:, None] if model.m == 2 else F
        scale = max(1.0, np.abs(fd).max())
        assert np.abs(F - fd).max() <= 1e-6 * scale


# -- integrating factor --------------------------------------------------------------------
@pytest.mark.parametrize('system_id', ['trikke', 'snakeboard', 'vi_snakeboard'])
def test_integrating_factor_solves_its_equation(system_id, model_of, derived) -> None:
    _need(system_id)
    model = model_of(system_id)
    rng = np.random.default_rng(13)
    h = 1e-6
    checked = 0
    for r in _regular_shapes(model, rng, 30):
        f0 = float(model.integrating_factor(r))
        if abs(f0) < 1e-2:
            continue
        sig = model.sigma_rp(r)[0]
        for j in range(model.m):
            e = np.zeros(model.m)
            e[j] = h
            fd = (np.log(abs(model.integrating_factor(r + e)))
                  - np.log(abs(model.integrating_factor(r - e)))) / (2 * h)
            assert abs(fd + sig[j]) <= 1e-6 * max(1.0, abs(sig[j]))
        checked += 1
    assert checked >= 10
    # sigma_pp vanishes identically (eq. 5.6), checked on the raw derivation.
    R = derived(system_id)
    _, _, sig_pp = momentum_equation(R)
    fn = sp.lambdify(R.base + R.parameters, sig_pp * R.A_den ** 2, 'numpy')
    defaults = [p.default for p in R.description.parameters]
    for r in _regular_shapes(model, rng, 5):
        assert abs(float(fn(*r, *defaults))) < 1e-9


# -- normalisation freedom (design/reduction.md step 8) ------------------------------------
def test_normalisation_free_quantities(derived) -> None:
    _need('snakeboard')
    R0 = derived('snakeboard')
    a1 = symbol('alpha1')
    variants = [R0]
    for scaling in (None, sp.cos(a1) + 2, (1, 0, 0)):
        desc = dataclasses.replace(R0.description, momentum_scaling=scaling)
        variants.append(reduce(desc))
    syms = R0.base + R0.parameters
    defaults = [p.default for p in R0.description.parameters]
    rng = np.random.default_rng(14)
    for _ in range(10):
        r = rng.uniform(0.2, 1.3, 2)
        vals = []
        for R in variants:
            A = np.asarray(sp.lambdify(syms, R.A, 'numpy')(*r, *defaults), dtype=float)
            Gb = np.asarray(sp.lambdify(syms, R.Gamma_bar, 'numpy')(*r, *defaults),
                            dtype=float).ravel()
            Sig = np.asarray(sp.lambdify(syms, R.Sigma, 'numpy')(*r, *defaults), dtype=float)
            vals.append((A, np.einsum('i,jk->ijk', Gb, Sig)))
        for A, GS in vals[1:]:
            assert np.allclose(A, vals[0][0], atol=1e-12)
            assert np.allclose(GS, vals[0][1], atol=1e-12)


# -- singular sets -------------------------------------------------------------------------
@pytest.mark.parametrize(('system_id', 'shape'), [
    ('snakeboard', (np.pi / 2, 0.3)),        # erratum 9: alpha1 = +-pi/2, any alpha2
    ('snakeboard', (-np.pi / 2, -1.1)),
    ('vi_snakeboard', (np.pi / 2, -np.pi / 2)),  # stated in 7.4.2
    ('vi_snakeboard', (np.pi, np.pi)),       # erratum 18 (L = R: cos a = -R/L)
    ('kinematic_snake', (0.4, -0.4)),        # erratum 9: alpha2 = -alpha1 (standard)
])
def test_singular_shapes(system_id, shape, model_of) -> None:
    _need(system_id)
    from gait_mechanics.errors import ModelError

    model = model_of(system_id)
    r = np.array(shape)
    assert model.is_singular(r)
    with pytest.raises(ModelError, match='singular'):
        model.A(r)
    grid = np.stack([r, r + 0.3], axis=1)
    A = model.A(grid, on_singular='nan')
    assert np.all(np.isnan(A[..., 0])) and np.all(np.isfinite(A[..., 1]))


# -- paths the catalog does not exercise -----------------------------------------------------
def test_integrating_factor_by_integration(derived) -> None:
    """The sympy.integrate route finds f for a gradient field the unit-row candidate misses."""
    from gait_mechanics.reduction.momentum import _integrate_factor

    _need('snakeboard')
    R = derived('snakeboard')
    a1, a2 = R.base
    target = sp.log(2 + sp.cos(a1)) + sp.sin(a2)  # ln f
    sig = sp.Matrix([-sp.diff(target, a1), -sp.diff(target, a2)])
    f, _, method, exact = _integrate_factor(R, sig)
    assert method.startswith('sympy.integrate') and exact
    ratio = sp.simplify(f / sp.exp(target))
    assert ratio.free_symbols == set() and ratio != 0


def test_one_wheel_system_has_two_momenta() -> None:
    """An SE(2) body with one skate: mixed with l - k = 2 (Omega from the null space)."""
    from gait_mechanics.description import Body, Parameter, SystemDescription, Wheel
    from gait_mechanics.model import compile_description

    a1, a2, mass = symbol('alpha1'), symbol('alpha2'), symbol('M')
    desc = SystemDescription(
        id='one_skate', title='one skate', section='-', group='SE(2)', base=(a1, a2),
        parameters=(Parameter('M', 1.0),),
        bodies=(Body('hull', mass, mass, (0, 0), 0),
                Body('arm', mass / 2, mass / 4, (sp.cos(a1), sp.sin(a1)), a1),
                Body('tail', mass / 3, mass / 5, (-sp.cos(a2), -sp.sin(a2)), a2)),
        wheels=(Wheel('skate', (sp.Rational(1, 2), 0), a1),))
    R = reduce(desc)
    assert (R.system_type, R.k, R.Omega.shape) == ('mixed', 1, (2, 3))
    model = compile_description(desc)
    rng = np.random.default_rng(15)
    for r in _regular_shapes(model, rng, 10):
        rd, p = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
        xi = -model.A(r) @ rd + model.Gamma(r) @ p
        w_xi, w_r = model.constraints(r)
        assert np.allclose(w_xi @ xi + w_r @ rd, 0.0, atol=1e-12)
        Mt = model.mass_matrix(r)
        mu = Mt[:3, :3] @ xi + Mt[:3, 3:] @ rd
        assert np.allclose(model.Omega(r) @ mu, p, atol=1e-12)   # p = Omega (I xi + IA r_dot)


@pytest.mark.parametrize('system_id', ['trikke', 'snakeboard', 'vi_snakeboard'])
def test_factored_determinant_equals_det_S(system_id, derived) -> None:
    """``(-1)^(l-1) g (Omega I Omega^T)`` equals det S computed by sympy's Berkowitz det."""
    _need(system_id)
    R = derived(system_id)
    fn = sp.lambdify(R.base + R.parameters,
                     [R.singular_matrix.det(method='bareiss'), R.A_den_factored], 'numpy')
    rng = np.random.default_rng(16)
    defaults = [p.default for p in R.description.parameters]
    for _ in range(10):
        a, b = fn(*rng.uniform(-3, 3, R.m), *defaults)
        assert np.isclose(a, b, rtol=1e-10, atol=1e-13)


def test_non_gradient_sigma_keeps_the_residual(derived) -> None:
    """Without an integrating factor the unit-row candidate is kept and flagged inexact."""
    from gait_mechanics.reduction.momentum import _integrate_factor

    _need('snakeboard')
    R = derived('snakeboard')
    a2 = R.base[1]
    sig = sp.Matrix([sp.sin(a2), 0])  # curl != 0: not a gradient
    _, grad_log_f, method, exact = _integrate_factor(R, sig)
    assert not exact and 'residual' in method and grad_log_f.shape == (2, 1)
