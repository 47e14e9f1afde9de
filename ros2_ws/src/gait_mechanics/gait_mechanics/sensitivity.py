"""
Net motion per cycle of a Fourier gait and its exact gradient with respect to the coefficients.

The gait is ``r_i(s) = a0_i + sum_k a_ik cos(k s) + b_ik sin(k s)``, ``s = 2 pi t / T``
(closed by construction).  From the identity at rest (g = e, rho = 0) the reduced equations

    xi = -A(r) r_dot + Gamma_bar(r) rho                      (eq. 5.9)
    rho_dot = r_dot^T Sigma(r) r_dot + (c(r) . r_dot) rho     (eq. 5.8; c = 0 when f is an
                                                               integrating factor, eq. 5.7)
    g_dot = g xi                                              (left-invariant reconstruction)

are integrated with a fixed-step classical Runge-Kutta scheme of order 4 on the joint state
(g as a matrix, rho), ``steps`` steps per cycle.  Because xi does not depend on g, one step is
``g_{n+1} = g_n Phi_n`` with ``Phi_n = I + h/6 (Y1 + 2 Y2 + 2 Y3 + Y4)``,
``Y1 = X1, Y_{s+1} = (I + c_s h Y_s) X_{s+1}`` (``X_s = hat(xi)`` at the stages).  The gradient
is the exact derivative of this discrete map (forward sensitivities of every stage, the
group product differentiated through prefix and suffix products), so it is the derivative of
the very objective computed, to rounding.  The shape derivatives of A, Gamma_bar, Sigma and c
come from the compiled symbolic model (:meth:`CompiledModel.A_jacobian` etc.).

The gait length (Section 9.5) is ``int sqrt(r_dot^T G(r) r_dot) dt`` by the periodic
trapezoidal rule on the half-step grid, with G the shape-space kinetic-energy metric of the
reduced Lagrangian at zero momentum, ``G = [-A; 1]^T M [-A; 1]`` (M the reduced mass matrix
of eq. 3.18; for a purely mechanical system this is ``m - IA^T I^-1 IA``), or the Euclidean
metric.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from gait_mechanics.errors import GaitError, ModelError

__all__ = ['METRICS', 'FourierLayout', 'NetMotion', 'net_motion']

METRICS = ('kinetic', 'euclidean')
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class FourierLayout:
    """
    The coefficient vector of a Fourier gait of order N in m base variables.

    Per base variable i, in order: ``a0_i, a_i1 .. a_iN, b_i1 .. b_iN`` (``2N + 1`` entries),
    the blocks of the m variables one after the other: ``P = m (2N + 1)`` coefficients.
    """

    m: int
    order: int

    @property
    def per_variable(self) -> int:
        """Return 2N + 1."""
        return 2 * self.order + 1

    @property
    def size(self) -> int:
        """Return P = m (2N + 1)."""
        return self.m * self.per_variable

    def basis(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return the Fourier basis, shape (2N+1, J), and its s-derivative at phases s (J,)."""
        s = np.asarray(s, dtype=float)
        k = np.arange(1, self.order + 1, dtype=float)[:, None]
        ks = k * s[None, :]
        B = np.concatenate([np.ones((1, s.size)), np.cos(ks), np.sin(ks)])
        dB = np.concatenate([np.zeros((1, s.size)), -k * np.sin(ks), k * np.cos(ks)])
        return B, dB

    def split(self, coefficients: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return (a0 (m,), a (m, N), b (m, N)) of a coefficient vector."""
        c = np.asarray(coefficients, dtype=float).reshape(self.m, self.per_variable)
        n = self.order
        return c[:, 0], c[:, 1:n + 1], c[:, n + 1:]

    def join(self, a0: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Return the coefficient vector of (a0, a, b) (the inverse of :meth:`split`)."""
        a0 = np.asarray(a0, dtype=float).reshape(self.m, 1)
        a = np.asarray(a, dtype=float).reshape(self.m, self.order)
        b = np.asarray(b, dtype=float).reshape(self.m, self.order)
        return np.concatenate([a0, a, b], axis=1).ravel()

    def project(self, r: np.ndarray) -> np.ndarray:
        """
        Return the coefficients of the order-N truncation of a closed curve.

        :param r: samples (m, J) at the phases ``2 pi j / J`` (J > 2N, uniform).
        """
        r = np.asarray(r, dtype=float)
        J = r.shape[1]
        if 2 * self.order >= J:
            raise GaitError(f'need more than {2 * self.order} samples to project, got {J}.')
        F = np.fft.rfft(r, axis=1) / J
        n = self.order
        a0 = F[:, 0].real
        a = 2.0 * F[:, 1:n + 1].real
        b = -2.0 * F[:, 1:n + 1].imag
        return self.join(a0, a, b)

    def curve(self, coefficients: np.ndarray, s: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
        """Return r (m, J) and dr/ds (m, J) at the phases s."""
        c = np.asarray(coefficients, dtype=float).reshape(self.m, self.per_variable)
        B, dB = self.basis(np.asarray(s, dtype=float).reshape(-1))
        return c @ B, c @ dB


@dataclass(frozen=True)
class NetMotion:
    """
    The net motion per cycle of a Fourier gait and its derivatives.

    :param net: fiber coordinates of g(T) from g(0) = e (angles continued along the cycle).
    :param net_jac: d net / d coefficients, shape (l, P).
    :param length: the gait length in the metric.
    :param length_grad: d length / d coefficients, shape (P,).
    :param rho_final: rho(T) (None without momentum).
    :param matrix: g(T) as a matrix.
    """

    net: np.ndarray
    net_jac: np.ndarray
    length: float
    length_grad: np.ndarray
    rho_final: float | None
    matrix: np.ndarray


def _hat_basis(group: Any) -> np.ndarray:
    """Return hat(e_a) for the basis of the Lie algebra, shape (l, d, d)."""
    return np.asarray(group.hat(np.eye(group.dim)), dtype=float)


def _coords_and_jac(group: Any, M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the fiber coordinates of a group matrix and d coords / d M, shape (l, d, d)."""
    d = M.shape[0]

    def atan2(u: tuple[int, int], v: tuple[int, int]) -> tuple[float, np.ndarray]:
        x, y = M[v], M[u]
        jac = np.zeros((d, d))
        n2 = x * x + y * y
        jac[u] += x / n2
        jac[v] += -y / n2
        return math.atan2(y, x), jac

    name = group.name
    if name == 'SE(2)':
        th, jth = atan2((1, 0), (0, 0))
        jx = np.zeros((d, d))
        jx[0, 2] = 1.0
        jy = np.zeros((d, d))
        jy[1, 2] = 1.0
        return np.array([M[0, 2], M[1, 2], th]), np.stack([jx, jy, jth])
    if name == 'SO(2)':
        th, jth = atan2((1, 0), (0, 0))
        return np.array([th]), jth[None]
    if name == 'SO(3)':
        al, jal = atan2((2, 1), (2, 2))
        ga, jga = atan2((1, 0), (0, 0))
        hy = math.hypot(M[2, 1], M[2, 2])
        u = -M[2, 0]
        n2 = u * u + hy * hy
        jbe = np.zeros((d, d))
        jbe[2, 0] = -hy / n2
        jhy = -u / n2
        jbe[2, 1] += jhy * M[2, 1] / hy
        jbe[2, 2] += jhy * M[2, 2] / hy
        return np.array([al, math.atan2(u, hy), ga]), np.stack([jal, jbe, jga])
    raise GaitError(f'no coordinate derivative for the group {name}.')


def _model_at(model: Any, r: np.ndarray, derivatives: bool = True) -> dict[str, np.ndarray]:
    """
    Evaluate what the integration needs at the grid shapes r (m, J).

    The derivatives are zero when ``derivatives`` is False (the gradient is not wanted).
    """
    m, J = r.shape
    if derivatives and not model.has_shape_derivatives:
        raise GaitError(f'{model.system_id}: exact gradients need the shape derivatives of the '
                        'symbolic route, and this model was compiled by the numeric route '
                        '(viscous systems, more than three base variables); the plain '
                        'integration (gradient=False) works.')

    def jac(fn: Any, shape: tuple[int, ...]) -> np.ndarray:
        return np.asarray(fn(r)) if derivatives else np.zeros((*shape, m, J))

    out = {'A': np.asarray(model.A(r)), 'dA': jac(model.A_jacobian, (model.l, m))}
    if model.has_momentum:
        if model.l - model.k != 1:
            raise GaitError(f'{model.system_id}: only one momentum component is supported.')
        out['Gb'] = np.asarray(model.Gamma_bar(r))[:, 0]
        out['dGb'] = jac(model.Gamma_bar_jacobian, (model.l, 1))[:, 0]
        out['Sig'] = np.asarray(model.Sigma(r))[0]
        out['dSig'] = jac(model.Sigma_jacobian, (1, m, m))[0]
        if not model.integrating_factor_exact:
            out['c'] = np.asarray(model.momentum_residual(r))[0]
            out['dc'] = jac(model.momentum_residual_jacobian, (1, m))[0]
    return out


def _metric(model: Any, r: np.ndarray, ev: dict[str, np.ndarray], metric: str,
            derivatives: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Return G (m, m, J) and dG/dr_p (m, m, m, J) of the shape metric."""
    m, J = r.shape
    if metric == 'euclidean':
        return (np.broadcast_to(np.eye(m)[:, :, None], (m, m, J)),
                np.zeros((m, m, m, J)))
    if metric != 'kinetic':
        raise GaitError(f'metric must be one of {", ".join(METRICS)}, got {metric!r}.')
    l = model.l  # noqa: E741 (the thesis name)
    Mm = np.asarray(model.mass_matrix(r))
    if not derivatives:
        Jm = np.concatenate([-ev['A'], np.broadcast_to(np.eye(m)[:, :, None], (m, m, J))])
        return np.einsum('ajn,abn,bkn->jkn', Jm, Mm, Jm), np.zeros((m, m, m, J))
    dMm = np.asarray(model.mass_matrix_jacobian(r))
    Jm = np.concatenate([-ev['A'], np.broadcast_to(np.eye(m)[:, :, None], (m, m, J))])
    dJ = np.concatenate([-ev['dA'], np.zeros((m, m, m, J))])
    del l
    G = np.einsum('ajn,abn,bkn->jkn', Jm, Mm, Jm)
    MJ = np.einsum('abn,bkn->akn', Mm, Jm)
    t1 = np.einsum('ajpn,akn->jkpn', dJ, MJ)
    dG = t1 + np.swapaxes(t1, 0, 1) + np.einsum('ajn,abpn,bkn->jkpn', Jm, dMm, Jm, optimize=True)
    return G, dG


def net_motion(model: Any, layout: FourierLayout, coefficients: np.ndarray, *,
               period: float = TWO_PI, steps: int = 256, metric: str = 'kinetic',
               gradient: bool = True) -> NetMotion:
    """
    Return the net motion per cycle of a Fourier gait and its exact gradient.

    :param model: a :class:`~gait_mechanics.model.CompiledModel`.
    :param layout: the coefficient layout (m must be the model's).
    :param coefficients: the coefficient vector (P,).
    :param period: seconds per cycle.
    :param steps: Runge-Kutta steps per cycle.
    :param metric: 'kinetic' or 'euclidean' (for the length).
    :param gradient: False to skip the sensitivities (``net_jac``, ``length_grad`` are then
        empty (l, 0) and (0,) arrays): the plain integration, as a finite-difference
        optimiser would use it.
    :raises ModelError: when the gait reaches the singular set (from the model) or its net
        motion or length overflows.
    """
    if layout.m != model.m:
        raise GaitError(f'the layout has {layout.m} base variables, {model.system_id} '
                        f'{model.m}.')
    c = np.asarray(coefficients, dtype=float).reshape(-1)
    if c.size != layout.size or not np.all(np.isfinite(c)):
        raise GaitError(f'coefficients must be {layout.size} finite numbers.')
    if isinstance(steps, bool) or int(steps) < 4:
        raise GaitError(f'steps must be an integer >= 4, got {steps!r}.')
    m, Q = layout.m, layout.per_variable
    P = layout.size if gradient else 0
    nst = int(steps)
    T = float(period)
    omega = TWO_PI / T
    h = T / nst
    J = 2 * nst + 1
    s = np.linspace(0.0, TWO_PI, J)                         # half-step grid in phase
    B, dB = layout.basis(s)
    cm = c.reshape(m, Q)
    r = cm @ B
    rd = omega * (cm @ dB)
    # dr_i/dc and dr_dot_i/dc: block i of the P coefficients is B (resp. omega dB).
    drdc = np.zeros((m, P, J))
    drddc = np.zeros((m, P, J))
    for i in range(m if gradient else 0):
        drdc[i, i * Q:(i + 1) * Q] = B
        drddc[i, i * Q:(i + 1) * Q] = omega * dB
    ev = _model_at(model, r, gradient)
    A, dA = ev['A'], ev['dA']
    xi_g = -np.einsum('ijn,jn->in', A, rd)
    dA_c = np.einsum('ijpn,pPn->ijPn', dA, drdc, optimize=True)          # dA/dc (l, m, P, J)
    dxi_g = -np.einsum('ijPn,jn->iPn', dA_c, rd) - np.einsum('ijn,jPn->iPn', A, drddc)

    group = model.group
    l = model.l  # noqa: E741
    rho_stage = np.zeros((4, nst))
    drho_stage = np.zeros((4, nst, P))
    rho_final = None
    if model.has_momentum:
        Sig, dSig = ev['Sig'], ev['dSig']
        a_t = np.einsum('jn,jkn,kn->n', rd, Sig, rd, optimize=True)
        dSig_c = np.einsum('jkpn,pPn->jkPn', dSig, drdc, optimize=True)
        da_t = (np.einsum('jn,jkPn,kn->Pn', rd, dSig_c, rd, optimize=True)
                + np.einsum('jPn,jkn,kn->Pn', drddc, Sig + np.swapaxes(Sig, 0, 1), rd,
                            optimize=True))
        if 'c' in ev:
            b_t = np.einsum('jn,jn->n', ev['c'], rd)
            db_t = (np.einsum('jpn,pPn,jn->Pn', ev['dc'], drdc, rd, optimize=True)
                    + np.einsum('jn,jPn->Pn', ev['c'], drddc))
        else:
            b_t = np.zeros(J)
            db_t = np.zeros((P, J))
        rho, drho = 0.0, np.zeros(P)
        for n in range(nst):
            j = (2 * n, 2 * n + 1, 2 * n + 1, 2 * n + 2)
            coef = (0.0, 0.5 * h, 0.5 * h, h)
            k_prev, dk_prev = 0.0, np.zeros(P)
            ks, dks = [], []
            for st in range(4):
                R = rho + coef[st] * k_prev
                dR = drho + coef[st] * dk_prev
                rho_stage[st, n] = R
                drho_stage[st, n] = dR
                k_prev = a_t[j[st]] + b_t[j[st]] * R
                dk_prev = da_t[:, j[st]] + db_t[:, j[st]] * R + b_t[j[st]] * dR
                ks.append(k_prev)
                dks.append(dk_prev)
            rho = rho + h / 6.0 * (ks[0] + 2 * ks[1] + 2 * ks[2] + ks[3])
            drho = drho + h / 6.0 * (dks[0] + 2 * dks[1] + 2 * dks[2] + dks[3])
        rho_final = float(rho)

    # Stage body velocities xi (4, nst, l) and their derivatives (4, nst, l, P).
    idx = np.stack([2 * np.arange(nst), 2 * np.arange(nst) + 1, 2 * np.arange(nst) + 1,
                    2 * np.arange(nst) + 2])
    xi = xi_g[:, idx].transpose(1, 2, 0)
    dxi = dxi_g[:, :, idx].transpose(2, 3, 0, 1)
    if model.has_momentum:
        Gb, dGb = ev['Gb'], ev['dGb']
        dGb_c = np.einsum('ipn,pPn->iPn', dGb, drdc, optimize=True)
        Gs = Gb[:, idx].transpose(1, 2, 0)                      # (4, nst, l)
        xi = xi + Gs * rho_stage[:, :, None]
        dxi = (dxi + dGb_c[:, :, idx].transpose(2, 3, 0, 1) * rho_stage[:, :, None, None]
               + Gs[:, :, :, None] * drho_stage[:, :, None, :])
    E = _hat_basis(group)                                       # (l, d, d)
    X = np.tensordot(xi, E, axes=([2], [0]))                      # (4, nst, d, d)
    dX = np.tensordot(dxi, E, axes=([2], [0]))                    # (4, nst, P, d, d)
    d = E.shape[1]
    eye = np.eye(d)
    Y = [X[0]]
    dY = [dX[0]]
    for st, cst in ((1, 0.5 * h), (2, 0.5 * h), (3, h)):
        L = eye + cst * Y[-1]
        Y.append(L @ X[st])
        dY.append(cst * (dY[-1] @ X[st][:, None]) + L[:, None] @ dX[st])
    Phi = eye + h / 6.0 * (Y[0] + 2 * Y[1] + 2 * Y[2] + Y[3])
    dPhi = h / 6.0 * (dY[0] + 2 * dY[1] + 2 * dY[2] + dY[3])
    prefix = np.empty((nst + 1, d, d))
    suffix = np.empty((nst + 1, d, d))
    prefix[0] = eye
    suffix[nst] = eye
    with np.errstate(all='ignore'):
        for n in range(nst):
            prefix[n + 1] = prefix[n] @ Phi[n]
            suffix[nst - 1 - n] = Phi[nst - 1 - n] @ suffix[nst - n]
        M = prefix[nst]
        dM = np.sum(prefix[:nst, None] @ dPhi @ suffix[1:, None], axis=0)
    if not (np.all(np.isfinite(prefix)) and np.all(np.isfinite(dM))):
        raise ModelError(f'{model.system_id}: the net motion of this gait is not finite in '
                         'floating point (it comes too close to the singular set).')
    net, dnet_dM = _coords_and_jac(group, M)
    if group.angle_indices:  # continue the angles along the cycle (as simulate does)
        path = np.asarray(group.coords(prefix), dtype=float)
        for a in group.angle_indices:
            cont = np.unwrap(path[:, a])[-1]
            net[a] = net[a] + TWO_PI * round((cont - net[a]) / TWO_PI)
    net_jac = np.einsum('iab,Pab->iP', dnet_dM, dM)

    G, dG = _metric(model, r, ev, metric, gradient)
    q = np.einsum('jn,jkn,kn->n', rd, G, rd, optimize=True)
    f = np.sqrt(np.maximum(q, 0.0))
    dq = (np.einsum('jn,jkpn,pPn,kn->Pn', rd, dG, drdc, rd, optimize=True)
          + np.einsum('jPn,jkn,kn->Pn', drddc, G + np.swapaxes(G, 0, 1), rd, optimize=True))
    with np.errstate(divide='ignore', invalid='ignore'):
        df = np.where(f > 0, dq / (2.0 * np.where(f > 0, f, 1.0)), 0.0)
    w = 0.5 * h                                                  # periodic trapezoid
    length = float(w * np.sum(f[:-1]))
    length_grad = w * np.sum(df[:, :-1], axis=1)
    if not (math.isfinite(length) and np.all(np.isfinite(length_grad))):
        raise ModelError(f'{model.system_id}: the length of this gait is not finite in '
                         'floating point (it comes too close to the singular set).')
    del l
    return NetMotion(net=net, net_jac=net_jac, length=length, length_grad=length_grad,
                     rho_final=rho_final, matrix=M)
