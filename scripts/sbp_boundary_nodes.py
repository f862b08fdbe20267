#!/usr/bin/python3
"""Rayleigh-wave phase speed of the order-6 summation-by-parts scheme when
the first particle layers below the free face sit at non-uniform depths
(boundary-optimised nodes in the sense of Mattsson, Almquist and van der
Weide, 2018): a numpy prototype built on scripts/sbp_rayleigh.py.

The depth line has nodes 0, d_1, ..., d_k, then unit spacing; the closure
rows of Q = H D and the norm weights solve the same SBP and boundary
accuracy (tau = 2) conditions as the project's closures, with the node
positions in the accuracy conditions; the five remaining free parameters
and the d_i are chosen by least squares of the Rayleigh-speed errors at 3,
4, 5, 6, 8, 12 particles per wavelength, the 1D spectral radius bounded by
1.05 times the (3,6) closure's (as `sbp_rayleigh.py --optimise`). The
narrow correction is left out of the rows that touch the non-uniform
nodes (its differences assume unit spacing).

Usage: scripts/sbp_boundary_nodes.py [k]   (k = 0 or 2; about 10 min for
2 on one core). k = 0 reproduces the optimised closure of the project
(+1.93 % at 3 ppw, +1.33 % at 4). Measured 2026-12-19 for k = 2: d =
0.20, 0.85, +1.73 % at 3 ppw, +1.07 % at 4, +0.35 % at 5, with a norm
weight of 0.066 on the third node (doc/theory.md, section 4).
"""
import math
import os
import sys

import numpy as np
from scipy.optimize import minimize

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sbp_rayleigh as S  # noqa: E402

INTERIOR = S.INTERIOR[6]
P = len(INTERIOR)
M_ROWS, TAU = 6, 2


def positions(n, d):
    """Nodes 0, d_1 .. d_k, then unit spacing."""
    x = np.arange(n, dtype=float)
    if len(d):
        k = len(d)
        x[1:k + 1] = d
        x[k + 1:] = d[-1] + np.arange(1, n - k)
    return x


def closure(d, params):
    """Closure rows Q (m x nc), norm weights h (m) on the nodes of d, the
    free directions of the conditions weighted by params."""
    m, nc = M_ROWS, M_ROWS + P
    nq = m * nc
    x = positions(nc + P + 2, d)

    def q_int(r, c):
        if c == r or abs(c - r) > P:
            return 0.0
        return (1 if c > r else -1) * INTERIOR[abs(c - r) - 1]

    rows, rhs = [], []
    for r in range(m):
        for c in range(nc):
            a = np.zeros(nq + m)
            b = -1.0 if r == 0 and c == 0 else 0.0
            a[r * nc + c] += 1
            if c < m:
                a[c * nc + r] += 1
            else:
                b -= q_int(c, r)
            rows.append(a)
            rhs.append(b)
    for r in range(m):
        for k in range(TAU + 1):
            a = np.zeros(nq + m)
            for c in range(nc):
                a[r * nc + c] = x[c] ** k
            if k:
                a[nq + r] = -k * x[r] ** (k - 1)
            rows.append(a)
            rhs.append(0.0)
    A, b = np.array(rows), np.array(rhs)
    x0 = np.linalg.lstsq(A, b, rcond=None)[0]
    _, sv, vt = np.linalg.svd(A)
    V = vt[(sv > 1e-10).sum():].T
    sol = x0 + V @ np.asarray(params[:V.shape[1]])
    return sol[:nq].reshape(m, nc), sol[nq:]


def line_operators(d, params, n):
    """D, norm h and narrow correction N on n nodes, both ends alike."""
    qb, hb = closure(d, params)
    m, nc = qb.shape
    Q = np.zeros((n, n))
    for r in range(m, n - m):
        for k, v in enumerate(INTERIOR, start=1):
            Q[r, r + k], Q[r, r - k] = v, -v
    Q[:m, :nc] = qb
    Q[n - m:, n - nc:] = -qb[::-1, ::-1]
    h = np.ones(n)
    h[:m] = hb
    h[n - m:] = hb[::-1]
    N = np.zeros((n, n))
    start = len(d)
    for q, w in S.NARROW[6]:
        c = np.array([(-1) ** (q - k) * math.comb(q, k) for k in range(q + 1)])
        for r in range(start, n - q - start):
            N[r:r + q + 1, r:r + q + 1] += w * np.outer(c, c)
    return Q / h[:, None], h, N


def spectral_radius(d, params):
    D, h, N = line_operators(d, params, 60)
    return max(np.linalg.eigvals((D.T * h) @ D / h[:, None] +
                                 N / h[:, None]).real)


def rayleigh_speed(d, params, ppw):
    k = 2 * math.pi / ppw
    n = int(round(6 * ppw)) + 1
    D, h, N = line_operators(d, params, n)
    g, nx = S.symbols(6, k)
    I, Z, H = np.eye(n), np.zeros((n, n)), np.diag(h)
    G = np.block([[1j * g * I, Z], [D, Z], [Z, 1j * g * I], [Z, D]])
    lam, mu = S.LAMBDA, S.MU
    C = np.array([[lam + 2 * mu, 0, 0, lam], [0, mu, mu, 0],
                  [0, mu, mu, 0], [lam, 0, 0, lam + 2 * mu]])
    K = G.conj().T @ np.kron(C, H) @ G
    K += np.block([[(lam + 2 * mu) * nx * H + mu * N, Z],
                   [Z, mu * nx * H + (lam + 2 * mu) * N]])
    r = 1 / np.sqrt(np.concatenate([h, h]))
    return math.sqrt(np.linalg.eigvalsh(r[:, None] * K * r[None, :])[0]) / k


def optimise(k, ppws=(3, 4, 5, 6, 8, 12), radius_allowance=1.05):
    cr = S.exact_rayleigh_speed()
    r_max = radius_allowance * S.spectral_radius(6)

    def unpack(z):
        return list(np.cumsum(np.abs(z[:k]))), z[k:]

    def objective(z):
        d, params = unpack(z)
        if k and (d[0] < 0.2 or d[-1] > k + 1.5):
            return 1e6
        _, h = closure(d, params)
        if min(h) < 0.05:
            return 1e6
        radius = spectral_radius(d, params)
        return sum((100 * (rayleigh_speed(d, params, p) / cr - 1)) ** 2
                   for p in ppws) + 1e3 * max(0.0, radius / r_max - 1) ** 2

    z = np.array([0.7] + [1.0] * (k - 1) + [0.0] * 5 if k else [0.0] * 5)
    z = minimize(objective, z, method='Powell',
                 options={'xtol': 1e-4, 'ftol': 1e-6, 'maxiter': 2000}).x
    d, params = unpack(z)
    print('nodes', np.round(d, 4), 'free parameters', np.round(params, 4))
    print('1D spectral radius %.3f (bound %.3f), norm weights %s' %
          (spectral_radius(d, params), r_max,
           np.round(closure(d, params)[1], 4)))
    print(' | '.join('%g ppw %+.2f %%' %
                     (p, 100 * (rayleigh_speed(d, params, p) / cr - 1))
                     for p in (3, 4, 5, 6, 8, 12, 16)))


if __name__ == '__main__':
    optimise(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
