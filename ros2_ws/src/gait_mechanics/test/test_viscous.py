"""
Viscous (low-Reynolds-number) systems: Purcell's swimmer against independent truths.

- the connection against a numeric route written here from the link geometry (each link's
  drag from its own velocity, the 3x3 force-and-torque balance solved with numpy);
- drag ratio 1: the swimmer is a floating chain of uniform rods (masses c l, inertia m l^2/12),
  whose connection comes from the momentum route (eq. 4.11); and no gait moves the arc-length
  centroid (it is then the centre of mass of a chain at zero momentum);
- the scallop theorem (a reciprocal gait gives no net motion; a reversed gait the inverse
  motion);
- small circles: the net motion of a circle of radius eps is -pi eps^2 (F - [A_1, A_2]) at
  its centre up to higher order (Magnus expansion of g_dot = g xi), checked for its order;
- mirror symmetry (reflection y -> -y maps the gait (a1, a2) to (-a1, -a2));
- the dissipation metric against the power dissipated link by link.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gait_mechanics.description import Body, SystemDescription, symbol
from gait_mechanics.gaits import ExpressionGait, get_gait
from gait_mechanics.model import compile_description, load_model
from gait_mechanics.simulate import simulate

SHAPES = np.random.default_rng(7).uniform(-2.5, 2.5, (2, 50))


Link = tuple[np.ndarray, np.ndarray, float, np.ndarray]


def _links(r: np.ndarray, length: float) -> list[Link]:
    """
    Return per link (centre p (2,), dp/dr (2, 2), angle phi, dphi/dr (2,)) in the body frame.

    Written from the chain itself: absolute angles (theta1, theta2, theta3) =
    (-alpha1, 0, alpha2), the middle link centred at the origin, joints at +-a/2.
    """
    a = length / 3
    a1, a2 = r
    angles = (-a1, 0.0, a2)
    # tail: joint at (-a/2, 0), centre a/2 further back along the tail link's axis
    tail = np.array([-a / 2 - a / 2 * math.cos(-a1), -a / 2 * math.sin(-a1)])
    dtail = np.array([[-a / 2 * math.sin(-a1), 0.0], [a / 2 * math.cos(-a1), 0.0]])
    head = np.array([a / 2 + a / 2 * math.cos(a2), a / 2 * math.sin(a2)])
    dhead = np.array([[0.0, -a / 2 * math.sin(a2)], [0.0, a / 2 * math.cos(a2)]])
    return [(tail, dtail, angles[0], np.array([-1.0, 0.0])),
            (np.zeros(2), np.zeros((2, 2)), angles[1], np.zeros(2)),
            (head, dhead, angles[2], np.array([0.0, 1.0]))]


def _wrench(r: np.ndarray, xi: np.ndarray, rdot: np.ndarray, length: float, k: float,
            c: float) -> np.ndarray:
    """Return the total drag (Fx, Fy, torque about the origin) for the velocities given."""
    total = np.zeros(3)
    a = length / 3
    for p, dp, phi, dphi in _links(r, a * 3):
        v = np.array([xi[0] - xi[2] * p[1], xi[1] + xi[2] * p[0]]) + dp @ rdot
        w = xi[2] + dphi @ rdot
        t = np.array([math.cos(phi), math.sin(phi)])  # link axis
        n = np.array([-t[1], t[0]])
        f = -c * a * (t @ v) * t - k * c * a * (n @ v) * n  # longitudinal + lateral drag
        tau = -k * c * a ** 3 / 12 * w + p[0] * f[1] - p[1] * f[0]
        total += np.array([f[0], f[1], tau])
    return total


def _numeric_A(r: np.ndarray, length: float = 1.0, k: float = 2.0, c: float = 1.0
               ) -> np.ndarray:
    """Return A from the 3x3 balance W(xi, r_dot) = 0 solved numerically: xi = -A r_dot."""
    K_xi = np.column_stack([_wrench(r, e, np.zeros(2), length, k, c) for e in np.eye(3)])
    K_r = np.column_stack([_wrench(r, np.zeros(3), e, length, k, c) for e in np.eye(2)])
    return np.linalg.solve(K_xi, K_r)  # K_xi xi + K_r r_dot = 0


@pytest.fixture(scope='module')
def swimmer():
    return load_model('purcell_swimmer')


def test_purcell_conventions(swimmer):
    """Three links of total length 1, drag ratio 2, c = 1; viscous, no momentum."""
    assert swimmer.system_type == 'viscous' and not swimmer.has_momentum
    assert swimmer.parameters == {'length': 1.0, 'drag_ratio': 2.0, 'c': 1.0}
    assert swimmer.base_coordinates == ('alpha1', 'alpha2')
    # straight: bending the head up (alpha2 > 0) alone turns the middle link clockwise and
    # pushes it up, the mirror of bending the tail (alpha1 > 0)
    A0 = swimmer.A(np.zeros(2))
    assert A0[2, 1] == pytest.approx(-A0[2, 0]) and A0[1, 0] == pytest.approx(A0[1, 1])


@pytest.mark.parametrize('params', [{}, {'length': 2.5, 'drag_ratio': 3.0, 'c': 0.7}])
def test_connection_against_independent_balance(swimmer, params):
    model = load_model('purcell_swimmer', params or None)
    p = model.parameters
    A = model.A(SHAPES)
    expected = np.stack([_numeric_A(SHAPES[:, i], p['length'], p['drag_ratio'], p['c'])
                         for i in range(SHAPES.shape[1])], axis=-1)
    assert np.max(np.abs(A - expected)) < 1e-12


def test_dissipation_metric_is_the_power(swimmer):
    """r_dot^T M r_dot equals -(W . velocity) summed over the links along xi = -A r_dot."""
    rng = np.random.default_rng(3)
    M = swimmer.metric(SHAPES)
    for i in range(SHAPES.shape[1]):
        r, rdot = SHAPES[:, i], rng.normal(size=2)
        xi = -_numeric_A(r) @ rdot
        power = 0.0
        for p, dp, phi, dphi in _links(r, 1.0):
            v = np.array([xi[0] - xi[2] * p[1], xi[1] + xi[2] * p[0]]) + dp @ rdot
            w = xi[2] + dphi @ rdot
            t = np.array([math.cos(phi), math.sin(phi)])
            n = np.array([-t[1], t[0]])
            a = 1 / 3
            power += a * (t @ v) ** 2 + 2 * a * (n @ v) ** 2 + 2 * a ** 3 / 12 * w ** 2
        assert rdot @ M[:, :, i] @ rdot == pytest.approx(power, rel=1e-12, abs=1e-15)
        assert np.allclose(M[:, :, i], M[:, :, i].T, atol=1e-15)
        assert np.all(np.linalg.eigvalsh(M[:, :, i]) > 0)


def _rod_chain(length: float, c: float) -> SystemDescription:
    """Return the floating chain of uniform rods of the swimmer's geometry (c l, m l^2/12)."""
    a1, a2 = symbol('alpha1'), symbol('alpha2')
    import sympy as sp

    a = sp.Rational(1, 3) * length
    mass, inertia = c * a, c * a * a ** 2 / 12
    return SystemDescription(
        id='rod_chain', title='rod chain', section='', group='SE(2)', base=(a1, a2),
        parameters=(), bodies=(
            Body('tail', mass, inertia, (-a / 2 - a / 2 * sp.cos(a1), a / 2 * sp.sin(a1)),
                 -a1),
            Body('middle', mass, inertia, (0, 0), 0),
            Body('head', mass, inertia, (a / 2 + a / 2 * sp.cos(a2), a / 2 * sp.sin(a2)), a2)))


def test_drag_ratio_one_is_a_floating_rod_chain():
    viscous = load_model('purcell_swimmer', {'drag_ratio': 1.0, 'c': 1.5})
    chain = compile_description(_rod_chain(1, 1.5), route='symbolic')
    assert chain.system_type == 'purely_mechanical'
    assert np.max(np.abs(viscous.A(SHAPES) - chain.A(SHAPES))) < 1e-12
    assert np.max(np.abs(viscous.height(SHAPES) - chain.height(SHAPES))) < 1e-12


def _centroid_world(result, model) -> np.ndarray:
    """Return the arc-length centroid (equal links: the mean of the centres) in the world."""
    out = []
    for i in range(result.r.shape[1]):
        centres = [p for p, *_ in _links(result.r[:, i], model.parameters['length'])]
        cb = np.mean(centres, axis=0)
        x, y, th = result.g[i]
        out.append([x + math.cos(th) * cb[0] - math.sin(th) * cb[1],
                    y + math.sin(th) * cb[0] + math.cos(th) * cb[1]])
    return np.asarray(out)


def test_drag_ratio_one_keeps_the_centroid():
    model = load_model('purcell_swimmer', {'drag_ratio': 1.0})
    gait = ExpressionGait(name='off', expressions=('0.5 + cos(t)', '-0.3 + 0.8*sin(t)'))
    res = simulate(model, gait, cycles=2)
    assert np.max(np.abs(res.net)) > 1e-3  # it does rotate ...
    c = _centroid_world(res, model)
    assert np.max(np.abs(c - c[0])) < 1e-9  # ... about its fixed centroid
    swim = simulate(load_model('purcell_swimmer'), gait, cycles=2)  # drag ratio 2 swims
    c2 = _centroid_world(swim, load_model('purcell_swimmer'))
    assert np.max(np.abs(c2 - c2[0])) > 1e-2


@pytest.mark.parametrize('gait_name', ['reciprocal'])
def test_scallop_theorem(swimmer, gait_name):
    res = simulate(swimmer, get_gait('purcell_swimmer', gait_name), cycles=3)
    assert np.max(np.abs(res.net)) < 1e-12
    other = ExpressionGait(name='line', expressions=('0.3 + sin(t)^3', '-0.2 - 0.7*sin(t)^3'))
    assert np.max(np.abs(simulate(swimmer, other).net)) < 1e-12


@pytest.mark.parametrize('gait_name', ['circle', 'square'])
def test_reversed_gait_inverts_the_motion(swimmer, gait_name):
    gait = get_gait('purcell_swimmer', gait_name)
    fwd, back = simulate(swimmer, gait), simulate(swimmer, gait.reversed())
    assert np.max(np.abs(fwd.net)) > 1e-3
    assert np.max(np.abs(fwd.net_matrix @ back.net_matrix - np.eye(3))) < 1e-10


def test_library_gaits_swim_without_turning(swimmer):
    """Loops symmetric about the straight shape: no net rotation (F^theta is odd)."""
    for name in ('circle', 'square'):
        net = simulate(swimmer, get_gait('purcell_swimmer', name)).net
        assert abs(net[0]) > 1e-2 and abs(net[0]) > 3 * abs(net[1]) and abs(net[2]) < 1e-12, net


def test_mirror_symmetry(swimmer):
    gait = ExpressionGait(name='g', expressions=('0.4 + cos(t)', '0.7*sin(2*t) - 0.2'))
    mirror = ExpressionGait(name='m', expressions=('-(0.4 + cos(t))', '-(0.7*sin(2*t) - 0.2)'))
    a, b = simulate(swimmer, gait).net, simulate(swimmer, mirror).net
    assert np.max(np.abs(a)) > 1e-3
    assert np.max(np.abs(b - a * np.array([1, -1, -1]))) < 1e-11


def _bracket(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """se(2) bracket of body velocities (x, y, theta) from the matrix commutator."""
    def hat(z):
        return np.array([[0, -z[2], z[0]], [z[2], 0, z[1]], [0, 0, 0]])
    C = hat(u) @ hat(v) - hat(v) @ hat(u)
    return np.array([C[0, 2], C[1, 2], C[1, 0]])


@pytest.mark.parametrize('r0', [(0.0, 0.0), (0.6, -0.4)])
def test_small_circles(swimmer, r0):
    """Net motion of a counter-clockwise circle ~ -pi eps^2 (F - [A_1, A_2]); order >= 3."""
    r0 = np.asarray(r0)
    A0 = swimmer.A(r0)
    F = swimmer.height(r0)
    lead = -(F - _bracket(A0[:, 0], A0[:, 1]))
    errs, errs_f = [], []
    epss = (0.08, 0.04, 0.02)
    for eps in epss:
        gait = ExpressionGait(name='c', expressions=(f'{float(r0[0])!r} + {eps!r}*cos(t)',
                                                     f'{float(r0[1])!r} + {eps!r}*sin(t)'))
        net = simulate(swimmer, gait).net
        errs.append(np.max(np.abs(net - math.pi * eps ** 2 * lead)))
        errs_f.append(abs(net[2] + math.pi * eps ** 2 * F[2]))  # theta: no bracket term
    orders = np.log2(np.asarray(errs[:-1]) / np.asarray(errs[1:]))
    assert np.all(orders > 2.7), (errs, orders)
    if abs(F[2]) > 1e-3:  # at the straight shape F^theta = 0 and theta stays 0 exactly
        assert np.all(np.log2(np.asarray(errs_f[:-1]) / np.asarray(errs_f[1:])) > 2.7), errs_f
    assert errs[-1] < 0.05 * math.pi * epss[-1] ** 2 * np.max(np.abs(lead))
