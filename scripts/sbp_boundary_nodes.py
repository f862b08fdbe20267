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
import os
import sys

import numpy as np
from scipy.optimize import minimize

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sbp_rayleigh as S  # noqa: E402

P = len(S.INTERIOR[6])
M_ROWS = 6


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
    A, b, m, nc = S.closure_system('optimised', positions(M_ROWS + P, d))
    x0 = np.linalg.lstsq(A, b, rcond=None)[0]
    _, sv, vt = np.linalg.svd(A)
    V = vt[(sv > 1e-10).sum():].T
    sol = x0 + V @ np.asarray(params[:V.shape[1]])
    return sol[:m * nc].reshape(m, nc), sol[m * nc:]


def operators(d, params):
    """(n, s) -> (D, h, N) of the depth line with the nodes of d."""
    return lambda n, s: S.line_operators('optimised', n, s,
                                         rows=closure(d, params),
                                         skip=len(d))


def spectral_radius(d, params):
    return S.spectral_radius('optimised', operators=operators(d, params))


def rayleigh_speed(d, params, ppw):
    return S.rayleigh_speed('optimised', ppw, operators=operators(d, params))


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
    print('nodes', np.round(d, 8), 'free parameters', np.round(params, 8))
    print('1D spectral radius %.3f (bound %.3f), norm weights %s' %
          (spectral_radius(d, params), r_max,
           np.round(closure(d, params)[1], 4)))
    print(' | '.join('%g ppw %+.2f %%' %
                     (p, 100 * (rayleigh_speed(d, params, p) / cr - 1))
                     for p in (3, 4, 5, 6, 8, 12, 16)))


if __name__ == '__main__':
    optimise(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
