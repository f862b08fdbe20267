#!/usr/bin/python3
"""Phase speed of the discrete Rayleigh wave of the summation-by-parts
scheme on a 2D half-space, an independent numpy prototype of the project's
operators (doc/theory.md, section 4).

Along the free face the field is a Fourier mode exp(i k x) (the interior
symbols: the central difference g(k) and the narrow correction); across it
the depth is a lattice line with the SBP first derivative D = H^-1 Q (the
closure solved from the SBP and accuracy conditions, minimum norm, as in
source/sph/sbp_derivative.cc), the diagonal norm H as mass and the narrow
correction N. The lowest eigenvalue of the energy form at wavenumber k is
the Rayleigh mode; its phase speed is compared with the exact c_R.

Usage: scripts/sbp_rayleigh.py [t ...]   (lambda = mu = rho = 1, depth 6
wavelengths). The last row leaves the narrow correction across the face out
(order 4). Each t adds t times the unit null vector of the order conditions
to the (3,6) closure (its one free parameter) and prints the spectral radius
of the 1D stiffness H^-1 (D^T H D + N) (60 points, s = 1) and the Rayleigh
errors with that closure.
"""
import sys
import math
import numpy as np

LAMBDA, MU = 1.0, 1.0

# Interior central difference (offsets 1..p), Strand's norm, narrow terms.
ORDERS = {
    4: ([2 / 3, -1 / 12], [17 / 48, 59 / 48, 43 / 48, 49 / 48],
        [(3, 1 / 18), (4, 1 / 144)]),
    6: ([3 / 4, -3 / 20, 1 / 60],
        [13649 / 43200, 12013 / 8640, 2711 / 4320, 5359 / 4320, 7877 / 8640,
         43801 / 43200],
        [(4, 1 / 80), (5, 1 / 600), (6, 1 / 3600)]),
}


def closure(order, free=0.0):
    interior, norm, _ = ORDERS[order]
    m, p = len(norm), len(interior)
    nc = m + p
    q_int = lambda r, c: 0.0 if c == r or abs(c - r) > p else \
        (1 if c > r else -1) * interior[abs(c - r) - 1]
    rows, rhs = [], []
    for r in range(m):
        for c in range(nc):
            a = np.zeros(m * nc)
            b = -1.0 if r == 0 and c == 0 else 0.0
            a[r * nc + c] += 1
            if c < m:
                a[c * nc + r] += 1
            else:
                b -= q_int(c, r)
            rows.append(a)
            rhs.append(b)
    for r in range(m):
        for k in range(order // 2 + 1):
            a = np.zeros(m * nc)
            for c in range(nc):
                a[r * nc + c] = float(c) ** k
            rows.append(a)
            rhs.append(norm[r] * k * float(r) ** (k - 1) if k else 0.0)
    A = np.array(rows)
    q = np.linalg.lstsq(A, np.array(rhs), rcond=None)[0]
    if free:
        # The unit null vector of the order conditions (order 6: one).
        _, sv, vt = np.linalg.svd(A)
        q = q + free * vt[-1] * (1 if vt[-1][np.argmax(abs(vt[-1]))] > 0 else -1)
    return q.reshape(m, nc)


def line_operators(order, n, s, free=0.0):
    interior, norm, narrow_terms = ORDERS[order]
    qb = closure(order, free)
    m, nc = qb.shape
    Q = np.zeros((n, n))
    for r in range(m, n - m):
        for k, v in enumerate(interior, start=1):
            Q[r, r + k], Q[r, r - k] = v, -v
    Q[:m, :nc] = qb
    Q[n - m:, n - nc:] = -qb[::-1, ::-1]
    h = np.ones(n)
    h[:m] = norm
    h[n - m:] = norm[::-1]
    N = np.zeros((n, n))
    for q, w in narrow_terms:
        d = np.array([(-1) ** (q - k) * math.comb(q, k) for k in range(q + 1)])
        for r in range(n - q):
            N[r:r + q + 1, r:r + q + 1] += w * np.outer(d, d) / s
    return Q / (h[:, None] * s), h * s, N


def symbols(order, theta):
    sig = math.sin(theta / 2) ** 2
    if order == 4:
        g = math.sin(theta) * (1 + 2 * sig / 3)
        compact = 4 * sig + 4 / 3 * sig ** 2
    else:
        g = math.sin(theta) * (1 + 2 * sig / 3 + 8 * sig ** 2 / 15)
        compact = 4 * sig + 4 / 3 * sig ** 2 + 32 / 45 * sig ** 3
    return g, compact - g * g


def rayleigh_speed(order, ppw, s=1.0, normal_correction=True, free=0.0):
    k = 2 * math.pi / (ppw * s)
    n = int(round(6 * ppw)) + 1
    D, h, N = line_operators(order, n, s, free)
    if not normal_correction:
        N = 0 * N
    g, nx = symbols(order, k * s)
    g, nx = g / s, nx / s ** 2
    I, Z, H = np.eye(n), np.zeros((n, n)), np.diag(h)
    # Rows: du_x/dx, du_x/dz, du_z/dx, du_z/dz.
    G = np.block([[1j * g * I, Z], [D, Z], [Z, 1j * g * I], [Z, D]])
    C = np.array([[LAMBDA + 2 * MU, 0, 0, LAMBDA], [0, MU, MU, 0],
                  [0, MU, MU, 0], [LAMBDA, 0, 0, LAMBDA + 2 * MU]])
    K = G.conj().T @ np.kron(C, H) @ G
    K += np.block([[(LAMBDA + 2 * MU) * nx * H + MU * N, Z],
                   [Z, MU * nx * H + (LAMBDA + 2 * MU) * N]])
    r = 1 / np.sqrt(np.concatenate([h, h]))
    w2 = np.linalg.eigvalsh(r[:, None] * K * r[None, :])
    return math.sqrt(w2[0]) / k


def exact_rayleigh_speed():
    cp2 = (LAMBDA + 2 * MU) / MU
    f = lambda c: (2 - c * c) ** 2 - 4 * math.sqrt(1 - c * c) * \
        math.sqrt(1 - c * c / cp2)
    lo, hi = 0.5, 0.999
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if f(lo) * f(mid) <= 0 else (mid, hi)
    return 0.5 * (lo + hi)


if __name__ == '__main__':
    cr = exact_rayleigh_speed()
    ppws = (4, 6, 8, 10, 16)
    print('exact c_R = %.6f (c_s = 1)' % cr)
    print('order | ' + ' | '.join('%d ppw' % p for p in ppws))
    for order in (4, 6):
        errs = [rayleigh_speed(order, p) / cr - 1 for p in ppws]
        print('%5d | ' % order + ' | '.join('%+.2e' % e for e in errs))
    errs = [rayleigh_speed(4, p, normal_correction=False) / cr - 1
            for p in ppws]
    print('4, no N across | ' + ' | '.join('%+.2e' % e for e in errs))
    for t in map(float, sys.argv[1:]):
        D, h, N = line_operators(6, 60, 1.0, t)
        radius = max(np.linalg.eigvals((D.T * h) @ D / h[:, None] +
                                       N / h[:, None]).real)
        errs = [rayleigh_speed(6, p, free=t) / cr - 1 for p in ppws]
        print('6, t = %+.2f (radius %.3f) | ' % (t, radius) +
              ' | '.join('%+.2e' % e for e in errs))
