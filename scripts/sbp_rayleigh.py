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
wavelengths) prints the errors of the order-4, the (3,6) and the optimised
order-6 closure (doc/theory.md, section 4). The last row leaves the narrow
correction across the face out (order 4). Each t adds t times the unit null vector of the order conditions
to the (3,6) closure (its one free parameter) and prints the spectral radius
of the 1D stiffness H^-1 (D^T H D + N) (60 points, s = 1) and the Rayleigh
errors with that closure.

       scripts/sbp_rayleigh.py --split   splits the optimised closure's
error into the part along the face (interior symbols of order 6 to 16,
or exact) and the part across it (the depth line at the lattice spacing,
or 8x finer), and prints the group speed of the (3,6) and the optimised
closure.

       scripts/sbp_rayleigh.py --optimise   (about a minute) recomputes the
five free parameters of the optimised closure (OPTIMISED_PINS below and in
source/sph/sbp_derivative.cc) from the (3,6) closure.

       scripts/sbp_rayleigh.py --optimise-group   (about ten minutes) the
same with the group-speed errors at 5-8 ppw added to the objective; it
prints the pins and the phase and group errors they give.

       scripts/sbp_rayleigh.py --group   the group speed of the optimised
closure split like --split (along the face: order 6, 8, 10 or exact;
across it: the lattice or 4x finer).

       scripts/sbp_rayleigh.py --drp t ...   replaces the order-6 interior
by the width-7 order-4 family with c_3 = t (t = 1/60 is the order-6
stencil), the narrow correction that keeps the compact order-6 second
difference along each axis, and prints its weights and the Rayleigh phase
and group errors with the optimised pins.
"""
import sys
import math
import numpy as np

LAMBDA, MU = 1.0, 1.0

# The closures, as in source/sph/sbp_derivative.cc: interior central
# difference (offsets 1..p), closure rows m, boundary accuracy tau, pinned
# norm weights {row: h} and pinned closure entries {(row, col): Q}, narrow
# terms (difference order, weight). The closure rows of Q = H D and the
# free norm weights solve Q + Q^T = diag(-1, 0, ...) where they meet the
# interior and Q x^k = H k x^{k-1}, k <= tau, plus the pins; minimum norm
# where that leaves freedom.
NARROW = {4: [(3, 1 / 18), (4, 1 / 144)],
          6: [(4, 1 / 80), (5, 1 / 600), (6, 1 / 3600)]}
INTERIOR = {4: [2 / 3, -1 / 12], 6: [3 / 4, -3 / 20, 1 / 60]}
STRAND = {4: [17 / 48, 59 / 48, 43 / 48, 49 / 48],
          6: [13649 / 43200, 12013 / 8640, 2711 / 4320, 5359 / 4320,
              7877 / 8640, 43801 / 43200]}
# Order 6, boundary accuracy 2: five free parameters (two norm weights,
# three entries of Q), chosen by `--optimise` (below).
OPTIMISED_PINS = ({2: 0.380162, 3: 1.334826},
                  {(1, 2): 0.198, (1, 3): 0.525157, (2, 3): 0.241903})
CLOSURES = {
    4: (4, 2, dict(enumerate(STRAND[4])), {}),
    6: (6, 3, dict(enumerate(STRAND[6])), {}),
    'optimised': (6, 2) + OPTIMISED_PINS,
}


def order_of(kind):
    return CLOSURES[kind][0]


def closure_system(kind, x=None):
    """The SBP and accuracy conditions on the closure rows of Q and the
    norm weights; x: the node positions (unit spacing when None; the
    accuracy conditions use them, e.g. for boundary-optimised nodes)."""
    order, tau, _, _ = CLOSURES[kind]
    interior = INTERIOR[order]
    m, p = order, len(interior)
    nc, nq = m + p, m * (m + len(interior))
    if x is None:
        x = np.arange(nc, dtype=float)
    q_int = lambda r, c: 0.0 if c == r or abs(c - r) > p else \
        (1 if c > r else -1) * interior[abs(c - r) - 1]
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
        for k in range(tau + 1):
            a = np.zeros(nq + m)
            for c in range(nc):
                a[r * nc + c] = x[c] ** k
            if k:
                a[nq + r] = -k * x[r] ** (k - 1)
            rows.append(a)
            rhs.append(0.0)
    return np.array(rows), np.array(rhs), m, nc


def closure(kind, free=0.0, pins=None):
    """Closure rows Q (m x nc, unit spacing) and norm weights h (m)."""
    A, b, m, nc = closure_system(kind)
    norm_pins, entry_pins = pins if pins else CLOSURES[kind][2:]
    rows, rhs = list(A), list(b)
    for r, v in norm_pins.items():
        a = np.zeros(A.shape[1])
        a[m * nc + r] = 1
        rows.append(a)
        rhs.append(v)
    for (r, c), v in entry_pins.items():
        a = np.zeros(A.shape[1])
        a[r * nc + c] = 1
        rows.append(a)
        rhs.append(v)
    M, y = np.array(rows), np.array(rhs)
    x = np.linalg.lstsq(M, y, rcond=None)[0]
    assert np.linalg.norm(M @ x - y) < 1e-10, 'inconsistent closure pins'
    if free:
        # The unit null vector of the order conditions ((3,6): one).
        _, sv, vt = np.linalg.svd(M)
        x = x + free * vt[-1] * (1 if vt[-1][np.argmax(abs(vt[-1]))] > 0 else -1)
    return x[:m * nc].reshape(m, nc), x[m * nc:]


def line_operators(kind, n, s, free=0.0, pins=None, rows=None, skip=0):
    """D, norm h and narrow correction N on n nodes, both ends alike; rows:
    closure (Q rows, h) to use instead of kind's; skip: rows at each end
    the narrow correction leaves out."""
    order = order_of(kind)
    qb, hb = rows if rows is not None else closure(kind, free, pins)
    m, nc = qb.shape
    Q = np.zeros((n, n))
    for r in range(m, n - m):
        for k, v in enumerate(INTERIOR[order], start=1):
            Q[r, r + k], Q[r, r - k] = v, -v
    Q[:m, :nc] = qb
    Q[n - m:, n - nc:] = -qb[::-1, ::-1]
    h = np.ones(n)
    h[:m] = hb
    h[n - m:] = hb[::-1]
    N = np.zeros((n, n))
    for q, w in NARROW[order]:
        d = np.array([(-1) ** (q - k) * math.comb(q, k) for k in range(q + 1)])
        for r in range(skip, n - q - skip):
            N[r:r + q + 1, r:r + q + 1] += w * np.outer(d, d) / s
    return Q / (h[:, None] * s), h * s, N


def spectral_radius(kind, free=0.0, pins=None, operators=None):
    """Largest eigenvalue of the 1D stiffness H^-1 (D^T H D + N), s = 1."""
    D, h, N = operators(60, 1.0) if operators else \
        line_operators(kind, 60, 1.0, free, pins)
    return max(np.linalg.eigvals((D.T * h) @ D / h[:, None] +
                                 N / h[:, None]).real)


def symbols(order, theta):
    """Interior symbols along the face at theta = k s: g of the central
    first difference of the order (s g / s = its wavenumber; the stencil of
    INTERIOR where it has one, else the series of arcsin, which the
    stencils of orders 4 and 6 equal) and the narrow correction
    theta_compact^2 - g^2 (the order's compact second difference, from the
    series); order 'exact' gives (theta, 0)."""
    if order == 'exact':
        return theta, 0.0
    sig = math.sin(theta / 2) ** 2
    f = math.factorial
    p = order // 2
    if order in INTERIOR:
        g = 2 * sum(ck * math.sin(k * theta)
                    for k, ck in enumerate(INTERIOR[order], start=1))
    else:
        g = math.sin(theta) * sum(4 ** n * f(n) ** 2 / f(2 * n + 1) * sig ** n
                                  for n in range(p))
    compact = sum(2 * 4 ** n * f(n - 1) ** 2 / f(2 * n) * sig ** n
                  for n in range(1, p + 1))
    return g, compact - g * g


def rayleigh_speed(kind, ppw, s=1.0, normal_correction=True, free=0.0,
                   pins=None, operators=None, tangential=None, refine=1):
    """operators(n, s) -> (D, h, N) of the depth line replaces the closure
    of kind (its interior order still sets the tangential symbols);
    tangential: the order of the symbols along the face instead of kind's
    ('exact': exact derivatives); refine: the depth line's spacing is
    s / refine (refine = 8: the depth direction nearly exact)."""
    order = order_of(kind) if tangential is None else tangential
    k = 2 * math.pi / (ppw * s)
    n = int(round(6 * ppw * refine)) + 1
    D, h, N = operators(n, s / refine) if operators else \
        line_operators(kind, n, s / refine, free, pins)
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


def rayleigh_group_speed(kind, ppw, s=1.0, **options):
    """d omega / d k of the discrete Rayleigh mode (central difference in
    k, the depth line's length fixed); options as for rayleigh_speed."""
    k, dk = 2 * math.pi / (ppw * s), 1e-3 * 2 * math.pi / (ppw * s)
    omega = lambda q: q * rayleigh_speed(kind, 2 * math.pi / (q * s), s,
                                         **options)
    return (omega(k + dk) - omega(k - dk)) / (2 * dk)


def exact_rayleigh_speed():
    cp2 = (LAMBDA + 2 * MU) / MU
    f = lambda c: (2 - c * c) ** 2 - 4 * math.sqrt(1 - c * c) * \
        math.sqrt(1 - c * c / cp2)
    lo, hi = 0.5, 0.999
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if f(lo) * f(mid) <= 0 else (mid, hi)
    return 0.5 * (lo + hi)


def optimise(ppws=(4, 5, 6, 8, 12), radius_allowance=1.05, group_ppws=(),
             group_weight=0.0, iterations=(3000, 3000)):
    """The five free parameters of the order-6 closure of boundary accuracy
    2: least squares of the Rayleigh-speed errors at ppws (in %) with the
    1D spectral radius at most radius_allowance times that of the (3,6)
    closure (a penalty), starting from the (3,6) closure (which belongs to
    the family). Without the bound the optimum reaches +0.89 % at 4 ppw
    (the along-face floor) with a 3.7x larger spectral radius."""
    from scipy.optimize import minimize
    cr = exact_rayleigh_speed()
    r_max = radius_allowance * spectral_radius(6)
    q6, h6 = closure(6)
    norm_rows = sorted(OPTIMISED_PINS[0])
    entries = sorted(OPTIMISED_PINS[1])
    x = np.array([h6[r] for r in norm_rows] + [q6[e] for e in entries])
    pins = lambda x: (dict(zip(norm_rows, x[:len(norm_rows)])),
                      dict(zip(entries, x[len(norm_rows):])))

    def objective(x):
        _, h = closure('optimised', pins=pins(x))
        if min(h) < 0.05:
            return 1e6
        radius = spectral_radius('optimised', pins=pins(x))
        return sum((100 * (rayleigh_speed('optimised', p, pins=pins(x)) /
                           cr - 1)) ** 2 for p in ppws) + \
            group_weight * sum((100 * (rayleigh_group_speed(
                'optimised', p, pins=pins(x)) / cr - 1)) ** 2
                for p in group_ppws) + \
            1e3 * max(0.0, radius / r_max - 1) ** 2

    for method, options in (('Powell', {'xtol': 1e-7, 'ftol': 1e-10}),
                            ('Nelder-Mead', {'xatol': 1e-7, 'fatol': 1e-10})):
        x = minimize(objective, x, method=method,
                     options=dict(options, maxiter=iterations[
                         method != 'Powell'])).x
    norm_pins, entry_pins = pins(x)
    print('optimised pins: norm %s, Q %s' %
          ({r: round(v, 6) for r, v in norm_pins.items()},
           {e: round(v, 6) for e, v in entry_pins.items()}))
    print('1D spectral radius %.3f (bound %.3f)' %
          (spectral_radius('optimised', pins=pins(x)), r_max))
    for p in (3, 4, 5, 6, 7, 8, 10, 12):
        print('%2d ppw: phase %+.3f %%, group %+.3f %%' % (
            p, 100 * (rayleigh_speed('optimised', p, pins=pins(x)) / cr - 1),
            100 * (rayleigh_group_speed('optimised', p, pins=pins(x)) / cr -
                   1)))


def order4_family(t):
    """The width-7 central first differences of order 4 with c_3 = t
    (consistency and the third-order condition fix c_1 and c_2; t = 1/60
    is the order-6 stencil) and the narrow terms (difference order q,
    weight) that make D^T D + N the compact order-6 second difference: the
    symbol 4 s + 4/3 s^2 + 32/45 s^3 (s = sin^2(theta / 2)) minus g^2 as a
    polynomial in s, whose coefficient of s^q is the weight of the q-th
    difference times 4^q."""
    P = np.polynomial.polynomial
    c2 = (-1 - 48 * t) / 12
    c = [(1 - 4 * c2 - 6 * t) / 2, c2, t]
    cos = np.array([1.0, -2.0])  # cos(theta) in s
    U = [np.array([1.0]), 2 * cos]  # sin(k theta) = sin(theta) U_{k-1}
    for _ in range(2, len(c)):
        U.append(P.polysub(P.polymul(2 * cos, U[-1]), U[-2]))
    g = np.zeros(1)
    for k, ck in enumerate(c, start=1):
        g = P.polyadd(g, 2 * ck * U[k - 1])
    g2 = P.polymul(P.polymul(g, g), np.array([0.0, 4.0, -4.0]))
    d = np.concatenate([P.polysub([0, 4, 4 / 3, 32 / 45], g2), np.zeros(8)])
    return c, [(q, d[q] / 4 ** q) for q in range(2, 7) if abs(d[q]) > 1e-14]


def use_interior(c, narrow):
    """The order-6 entries (closures, narrow terms and, through INTERIOR,
    the symbols along the face) with the interior stencil c."""
    INTERIOR[6], NARROW[6] = list(c), list(narrow)


if __name__ == '__main__':
    if sys.argv[1:] == ['--optimise']:
        optimise()
        sys.exit()
    if sys.argv[1:] == ['--optimise-group']:
        optimise(group_ppws=(5, 6, 7, 8), group_weight=1.0,
                 iterations=(25, 600))
        sys.exit()
    if sys.argv[1:] == ['--group']:
        cr = exact_rayleigh_speed()
        ppws = (4, 5, 6, 7, 8)
        print('group speed, along face, depth line | ' +
              ' | '.join('%d ppw' % p for p in ppws))
        for tangential in (6, 8, 10, 'exact'):
            for refine in (1, 4):
                errs = [rayleigh_group_speed('optimised', p,
                                             tangential=tangential,
                                             refine=refine) / cr - 1
                        for p in ppws]
                print('%s, %s | ' % (tangential, 'lattice' if refine == 1
                                     else 's/4') +
                      ' | '.join('%+.2f %%' % (100 * e) for e in errs))
        sys.exit()
    if sys.argv[1:2] == ['--drp']:
        cr = exact_rayleigh_speed()
        for t in map(float, sys.argv[2:]):
            c, narrow = order4_family(t)
            use_interior(c, narrow)
            print('c_3 = %.4f: c = %s, narrow %s, 1D spectral radius %.3f' %
                  (t, ', '.join('%.5f' % v for v in c),
                   ', '.join('%d: %+.6f' % qw for qw in narrow),
                   spectral_radius('optimised')))
            print('  phase ' + ', '.join(
                '%d ppw %+.2f %%' % (p, 100 * (rayleigh_speed(
                    'optimised', p) / cr - 1)) for p in (3, 4, 5, 6, 8)))
            print('  group ' + ', '.join(
                '%d ppw %+.2f %%' % (p, 100 * (rayleigh_group_speed(
                    'optimised', p) / cr - 1)) for p in (4, 5, 6, 7, 8)))
        sys.exit()
    if sys.argv[1:] == ['--split']:
        # Which direction carries the optimised closure's Rayleigh error:
        # the symbols along the face (order 6, 8, 10, 16 or exact) times
        # the depth line at the lattice spacing or 8x finer.
        cr = exact_rayleigh_speed()
        ppws = (3, 4, 5, 6)
        print('along face, depth line | ' +
              ' | '.join('%d ppw' % p for p in ppws))
        for tangential in (6, 8, 10, 16, 'exact'):
            for refine in (1, 8):
                errs = [rayleigh_speed('optimised', p, tangential=tangential,
                                       refine=refine) / cr - 1 for p in ppws]
                print('%s, %s | ' % (tangential, 'lattice' if refine == 1
                                     else 'exact (s/8)') +
                      ' | '.join('%+.2f %%' % (100 * e) for e in errs))
        # The packet travels at the group speed: its error is several
        # times the phase error where the phase error changes fastest.
        for kind in (6, 'optimised'):
            errs = [rayleigh_group_speed(kind, p) / cr - 1 for p in ppws]
            print('group speed, closure %s | ' % kind +
                  ' | '.join('%+.2f %%' % (100 * e) for e in errs))
        sys.exit()
    cr = exact_rayleigh_speed()
    ppws = (4, 5, 6, 8, 10, 16)
    print('exact c_R = %.6f (c_s = 1)' % cr)
    print('closure (1D spectral radius) | ' +
          ' | '.join('%d ppw' % p for p in ppws))
    for kind in (4, 6, 'optimised'):
        errs = [rayleigh_speed(kind, p) / cr - 1 for p in ppws]
        print('%s (%.3f) | ' % (kind, spectral_radius(kind)) +
              ' | '.join('%+.2e' % e for e in errs))
    errs = [rayleigh_speed(4, p, normal_correction=False) / cr - 1
            for p in ppws]
    print('4, no N across | ' + ' | '.join('%+.2e' % e for e in errs))
    for t in map(float, sys.argv[1:]):
        errs = [rayleigh_speed(6, p, free=t) / cr - 1 for p in ppws]
        print('6, t = %+.2f (radius %.3f) | ' % (t, spectral_radius(6, t)) +
              ' | '.join('%+.2e' % e for e in errs))
