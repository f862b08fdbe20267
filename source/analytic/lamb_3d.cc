#include <elastosph/analytic/lamb_3d.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <queue>
#include <stdexcept>

namespace elastosph::analytic
{
  using cplx = std::complex<double>;

  // ------------------------------------------------------------------ Material
  double
  Material::p_wave_speed() const
  {
    return std::sqrt((lambda + 2.0 * mu) / rho);
  }

  double
  Material::s_wave_speed() const
  {
    return std::sqrt(mu / rho);
  }

  double
  Material::poisson_ratio() const
  {
    return lambda / (2.0 * (lambda + mu));
  }

  void
  Material::check() const
  {
    if (!(rho > 0.0) || !(mu > 0.0) || !std::isfinite(rho) ||
        !std::isfinite(mu) || !std::isfinite(lambda))
      throw std::invalid_argument("material: need rho > 0 and mu > 0");
    const double nu = poisson_ratio();
    if (!(nu >= -1e-14 && nu < 0.5) || lambda + mu <= 0.0)
      throw std::invalid_argument(
        "material: the analytic references need 0 <= nu < 1/2 (got nu = " +
        std::to_string(nu) + ")");
  }

  namespace
  {
    double
    rayleigh_y(const double k2)
    {
      // y = (c_R/c_s)^2 solves y^3 - 8y^2 + (24 - 16 k2) y - 16 (1 - k2) = 0,
      // the Rayleigh equation rationalised; g(0) < 0 < g(1) = 1 and the root
      // in (0, 1) is unique, so bisection to machine precision is safe.
      auto g = [k2](double y) {
        return ((y - 8.0) * y + (24.0 - 16.0 * k2)) * y - 16.0 * (1.0 - k2);
      };
      double lo = 0.0, hi = 1.0;
      for (int i = 0; i < 200 && hi - lo > 1e-17; ++i)
        {
          const double mid         = 0.5 * (lo + hi);
          (g(mid) < 0.0 ? lo : hi) = mid;
        }
      return 0.5 * (lo + hi);
    }
  } // namespace

  double
  rayleigh_speed(const Material &material)
  {
    material.check();
    const double cs = material.s_wave_speed();
    const double cp = material.p_wave_speed();
    return cs * std::sqrt(rayleigh_y(cs * cs / (cp * cp)));
  }

  // ---------------------------------------------------------------- internal
  namespace internal
  {
    RayleighPoles::RayleighPoles(const double k2_)
      : k2(k2_)
      , k(std::sqrt(k2_))
    {
      const double y = rayleigh_y(k2);
      x_r            = 1.0 / y;
      gamma          = std::sqrt(x_r);
      // D(x) = L (x - x1)(x - x2)(x - x_r): deflate to the spurious pair.
      const double L    = -16.0 * (1.0 - k2);
      const double s    = -(24.0 - 16.0 * k2) / L - x_r;
      const double p    = -1.0 / (L * x_r);
      const double disc = s * s - 4.0 * p;
      cplx         x1, x2;
      // Near a double root (nu close to 0.2631) the partial fractions
      // cancel catastrophically; a symmetric 1e-6 split of the pair
      // changes the result by O(1e-12) only (the sum over the pair is a
      // divided difference of an analytic function).
      const double min_split = 1e-6;
      if (disc >= 0.0)
        {
          const double h = std::max(0.5 * std::sqrt(disc), 0.5 * min_split);
          x1             = 0.5 * s - h;
          x2             = 0.5 * s + h;
        }
      else
        {
          const double h = 0.5 * std::sqrt(-disc);
          if (h < 0.5 * min_split)
            {
              x1 = 0.5 * s - 0.5 * min_split;
              x2 = 0.5 * s + 0.5 * min_split;
            }
          else
            {
              x1 = cplx(0.5 * s, -h);
              x2 = cplx(0.5 * s, h);
            }
        }
      const std::array<cplx, 3> roots = {{x1, x2, cplx(x_r, 0.0)}};
      for (unsigned int i = 0; i < 3; ++i)
        {
          cplx dprime = L;
          for (unsigned int j = 0; j < 3; ++j)
            if (j != i)
              dprime *= (roots[i] - roots[j]);
          const cplx c = roots[i];
          const cplx A = (1.0 - 2.0 * c) * (1.0 - 2.0 * c) / dprime;
          const cplx B = 4.0 * c * (c - k2) / dprime;
          int        kind;
          if (i == 2)
            kind = 2;
          else if (c.imag() == 0.0)
            kind = 0;
          else
            kind = 1;
          // Spurious real roots lie in (0, k2] (D > 0 on (k2, 1) and for
          // x < 0); clamp rounding so that sqrt(alpha - c) stays real.
          cplx cc = c;
          if (kind == 0 && cc.real() > k2)
            cc = k2;
          terms[2 * i]     = PoleTerm{cc, A, k2, kind};
          terms[2 * i + 1] = PoleTerm{cc, B, 1.0, kind};
        }
    }

    const std::vector<std::array<double, 2>> &
    gauss_legendre_01(const unsigned int n)
    {
      static std::mutex                                                 m;
      static std::map<unsigned int, std::vector<std::array<double, 2>>> cache;
      std::lock_guard<std::mutex>                                       lock(m);
      auto it = cache.find(n);
      if (it != cache.end())
        return it->second;
      auto legendre = [n](double x, double &dp) {
        double p0 = 1.0, p1 = x;
        for (unsigned int j = 2; j <= n; ++j)
          {
            const double p2 = ((2.0 * j - 1.0) * x * p1 - (j - 1.0) * p0) / j;
            p0              = p1;
            p1              = p2;
          }
        dp = n * (x * p1 - p0) / (x * x - 1.0);
        return p1;
      };
      std::vector<std::array<double, 2>> rule(n);
      for (unsigned int i = 0; i < n; ++i)
        {
          // Newton on P_n from the usual cosine initial guess.
          double x  = std::cos(M_PI * (i + 0.75) / (n + 0.5));
          double dp = 0.0;
          for (int iter = 0; iter < 100; ++iter)
            {
              const double dx = legendre(x, dp) / dp;
              x -= dx;
              if (std::abs(dx) < 1e-16)
                break;
            }
          legendre(x, dp);
          const double w = 2.0 / ((1.0 - x * x) * dp * dp);
          rule[i]        = {{0.5 * (1.0 - x), 0.5 * w}};
        }
      return cache.emplace(n, std::move(rule)).first->second;
    }

    double
    integrate_clustered(const std::function<double(double)> &f,
                        const double                         a,
                        const double                         b,
                        const unsigned int                   n)
    {
      if (!(b > a))
        return 0.0;
      const auto  &rule = gauss_legendre_01(n);
      double       sum  = 0.0;
      const double h    = b - a;
      for (const auto &q : rule)
        {
          const double u  = q[0];
          const double g  = u * u * (3.0 - 2.0 * u);
          const double dg = 6.0 * u * (1.0 - u);
          sum += q[1] * dg * f(a + h * g);
        }
      return sum * h;
    }

    namespace
    {
      const double xgk[8] = {0.991455371120812639206854697526329,
                             0.949107912342758524526189684047851,
                             0.864864423359769072789712788640926,
                             0.741531185599394439863864773280788,
                             0.586087235467691130294144845693013,
                             0.405845151377397166906606412076961,
                             0.207784955007898467600689403773245,
                             0.000000000000000000000000000000000};
      const double wgk[8] = {0.022935322010529224963732008058970,
                             0.063092092629978553290700663189204,
                             0.104790010322250183839876322541518,
                             0.140653259715525918745189590510238,
                             0.169004726639267902826583426598550,
                             0.190350578064785409913256402421014,
                             0.204432940075298892414161999234649,
                             0.209482141084727828012999174891714};
      const double wg[4]  = {0.129484966168869693270611432679082,
                             0.279705391489276667901467771423780,
                             0.381830050505118944950369775488975,
                             0.417959183673469387755102040816327};

      void
      gk15(const std::function<double(double)> &f,
           double                               a,
           double                               b,
           double                              &result,
           double                              &error)
      {
        const double c = 0.5 * (a + b), h = 0.5 * (b - a);
        const double fc = f(c);
        double       rk = fc * wgk[7], rg = fc * wg[3];
        for (int j = 0; j < 7; ++j)
          {
            const double f1 = f(c - h * xgk[j]), f2 = f(c + h * xgk[j]);
            rk += wgk[j] * (f1 + f2);
            if (j % 2 == 1)
              rg += wg[j / 2] * (f1 + f2);
          }
        result = rk * h;
        error  = std::abs((rk - rg) * h);
      }
    } // namespace

    double
    integrate_adaptive(const std::function<double(double)> &f,
                       const double                         a,
                       const double                         b,
                       const double                         abs_tol,
                       const double                         rel_tol,
                       const unsigned int                   max_depth)
    {
      if (!(b > a))
        return 0.0;
      const double h  = b - a;
      auto         fu = [&](double u) {
        const double g  = u * u * (3.0 - 2.0 * u);
        const double dg = 6.0 * u * (1.0 - u);
        return dg == 0.0 ? 0.0 : dg * f(a + h * g);
      };
      // Global adaptive bisection: always split the interval with the
      // largest error estimate, within a fixed budget of intervals so that
      // an unreachable tolerance costs time linearly, never exponentially.
      struct Piece
      {
        double a, b, r, e;
        bool
        operator<(const Piece &o) const
        {
          return e < o.e;
        }
      };
      std::priority_queue<Piece> heap;
      Piece                      first{0.0, 1.0, 0.0, 0.0};
      gk15(fu, 0.0, 1.0, first.r, first.e);
      heap.push(first);
      double             total = first.r, err = first.e;
      const unsigned int max_pieces = 50u * std::max(1u, max_depth);
      for (unsigned int it = 0; it < max_pieces; ++it)
        {
          const double tol = std::max(abs_tol / h, rel_tol * std::abs(total));
          if (err <= tol)
            break;
          const Piece p = heap.top();
          if (p.b - p.a < 1e-15)
            break;
          heap.pop();
          const double m = 0.5 * (p.a + p.b);
          Piece        l{p.a, m, 0, 0}, r{m, p.b, 0, 0};
          gk15(fu, l.a, l.b, l.r, l.e);
          gk15(fu, r.a, r.b, r.r, r.e);
          total += l.r + r.r - p.r;
          err += l.e + r.e - p.e;
          heap.push(l);
          heap.push(r);
        }
      // re-sum to avoid drift from the running updates
      double sum = 0.0;
      while (!heap.empty())
        {
          sum += heap.top().r;
          heap.pop();
        }
      return h * sum;
    }

    double
    convolve_split(const std::function<double(double)> &g,
                   const std::function<double(double)> &Q,
                   const double                         t,
                   const std::vector<double>           &q_breaks,
                   const double                         g_support_end,
                   const unsigned int                   n)
    {
      if (!(t > 0.0))
        return 0.0;
      std::vector<double> b = {0.0, t};
      for (double s : q_breaks)
        if (s > 0.0 && s < t)
          b.push_back(s);
      const double lo = t - g_support_end; // g(t - s') = 0 for s' < lo
      // resolve the pulse: pieces no longer than an eighth of its support
      const int n_sub = 8;
      for (int i = 1; i <= n_sub; ++i)
        {
          const double s = t - g_support_end * i / n_sub;
          if (s > 0.0 && s < t)
            b.push_back(s);
        }
      std::sort(b.begin(), b.end());
      double sum = 0.0;
      for (std::size_t i = 0; i + 1 < b.size(); ++i)
        {
          if (b[i + 1] <= lo)
            continue;
          sum += integrate_clustered([&](double s) { return g(t - s) * Q(s); },
                                     b[i],
                                     b[i + 1],
                                     n);
        }
      return sum;
    }

    Trace
    smooth_pulse_trace(
      const TimeHistory                                  &f,
      const double                                        A,
      const std::vector<double>                          &times,
      const std::function<Lamb3D::PatchResponse(double)> &response)
    {
      // Tabulate the ramp response R and its derivative G_H on a uniform
      // grid, interpolate R by cubic Hermite (exact slopes), and convolve
      // with f'' (displacement) and f''' (velocity): integrating by parts
      // twice moves the derivatives onto the smooth pulse so that only the
      // smoother R enters. Jump terms at t = 0 (Ricker) use direct values.
      Trace out;
      out.time = times;
      out.displacement_z.assign(times.size(), 0.0);
      out.velocity_z.assign(times.size(), 0.0);
      const double T    = f.duration();
      double       tmax = 0.0;
      for (double t : times)
        tmax = std::max(tmax, t);
      if (!(tmax > 0.0))
        return out;
      const double       h_target = T / 200.0;
      const unsigned int n_cells =
        std::max<unsigned int>(8,
                               static_cast<unsigned int>(
                                 std::ceil(tmax / h_target)));
      const double        h = tmax / n_cells;
      std::vector<double> R(n_cells + 1), G(n_cells + 1);
      for (unsigned int j = 0; j <= n_cells; ++j)
        {
          const Lamb3D::PatchResponse pr = response(j * h);
          R[j]                           = pr.ramp;
          G[j]                           = pr.heaviside;
        }
      auto R_interp = [&](double s) {
        if (s <= 0.0)
          return 0.0;
        const unsigned int j =
          std::min<unsigned int>(static_cast<unsigned int>(s / h), n_cells - 1);
        const double u   = (s - j * h) / h;
        const double h00 = (1 + 2 * u) * (1 - u) * (1 - u);
        const double h10 = u * (1 - u) * (1 - u);
        const double h01 = u * u * (3 - 2 * u), h11 = u * u * (u - 1);
        return h00 * R[j] + h10 * h * G[j] + h01 * R[j + 1] +
               h11 * h * G[j + 1];
      };
      const auto &rule = gauss_legendre_01(4);
      auto        conv = [&](unsigned int order, double t) {
        // int_{max(0, t - supp)}^{t} f^(order)(t - s) R(s) ds, cellwise Gauss
        const double       lo = std::max(0.0, t - f.effective_support_end());
        double             sum = 0.0;
        const unsigned int j0  = static_cast<unsigned int>(lo / h);
        for (unsigned int j = j0; j * h < t; ++j)
          {
            const double a = std::max(lo, j * h), b = std::min(t, (j + 1) * h);
            if (!(b > a))
              continue;
            for (const auto &q : rule)
              {
                const double s = a + (b - a) * q[0];
                sum +=
                  q[1] * (b - a) * f.derivative(t - s, order) * R_interp(s);
              }
          }
        return sum;
      };
      const double f0 = f.value(0), f1 = f.derivative(0, 1),
                   f2       = f.derivative(0, 2);
      const bool jump_terms = (f0 != 0.0 || f1 != 0.0 || f2 != 0.0);
      for (std::size_t i = 0; i < times.size(); ++i)
        {
          const double t = times[i];
          if (!(t > 0.0))
            continue;
          Lamb3D::PatchResponse direct;
          if (jump_terms)
            direct = response(t);
          out.displacement_z[i] =
            A * (f0 * direct.heaviside + f1 * direct.ramp + conv(2, t));
          out.velocity_z[i] = A * (f0 * direct.rate + f1 * direct.heaviside +
                                   f2 * direct.ramp + conv(3, t));
        }
      return out;
    }
    void
    zero_before_first_arrival(Trace &trace, const double first_arrival)
    {
      for (std::size_t i = 0; i < trace.time.size(); ++i)
        if (trace.time[i] < first_arrival)
          trace.displacement_z[i] = trace.velocity_z[i] = 0.0;
    }
  } // namespace internal

  // --------------------------------------------------------------- the terms
  namespace
  {
    using internal::PoleTerm;

    /// S, W = S (c - tau^2) and P1 = int S dtau for one term, tau >=
    /// sqrt(alpha).
    struct TermValues
    {
      cplx S, W, P1;
    };

    TermValues
    term_values(const PoleTerm &q,
                const double    tau,
                const double    gamma,
                const bool      need_p1)
    {
      const double t2 = tau * tau;
      TermValues   v;
      switch (q.kind)
        {
          case 0:
            {
              // real spurious root c < alpha: S = sqrt((alpha-c)/(tau^2-c))
              const double c = q.c.real();
              const double e = std::sqrt(std::max(q.alpha - c, 0.0));
              const double s = std::sqrt(t2 - c);
              v.S            = e / s;
              v.W            = -e * s;
              v.P1 = need_p1 ? e * std::acosh(tau / std::sqrt(c)) : 0.0;
              break;
            }
          case 1:
            {
              // complex root: principal branches are continuous along real
              // tau and consistent (see doc/analytic.md)
              const cplx c = q.c;
              v.S          = std::sqrt((c - q.alpha) / (c - t2));
              v.W          = v.S * (c - t2);
              v.P1         = need_p1
                               ? std::sqrt(c - q.alpha) * std::asin(tau / std::sqrt(c))
                               : cplx(0.0);
              break;
            }
          default:
            {
              // Rayleigh root: the term is constant beyond it (the PV of
              // the Cagniard integral is pi there)
              const double c = q.c.real();
              const double e = std::sqrt(c - q.alpha);
              if (tau < gamma)
                {
                  const double s = std::sqrt(c - t2);
                  v.S            = e / s;
                  v.W            = e * s;
                  v.P1           = need_p1
                                     ? e * std::asin(std::min(tau / std::sqrt(c), 1.0))
                                     : 0.0;
                }
              else
                {
                  v.S  = 0.0;
                  v.W  = 0.0;
                  v.P1 = e * 0.5 * M_PI;
                }
            }
        }
      return v;
    }

    /// Phi = int (1 - S)/tau^2 = -1/tau + W/(c tau).
    cplx
    phi_of(const PoleTerm &q, const double tau, const TermValues &v)
    {
      return -1.0 / tau + v.W / (q.c * tau);
    }

    /// Psi = int tau Phi = -tau + (tau W + c P1)/(2c).
    cplx
    psi_of(const PoleTerm &q, const double tau, const TermValues &v)
    {
      return -tau + (tau * v.W + q.c * v.P1) / (2.0 * q.c);
    }

    cplx
    phi_infinity(const PoleTerm &q)
    {
      if (q.kind == 0)
        return -std::sqrt(std::max(q.alpha - q.c.real(), 0.0)) / q.c.real();
      return -std::sqrt(q.alpha - q.c) / q.c;
    }

    /// J, M and optionally N at sigma in one pass over the terms.
    struct ShapeValues
    {
      double J = 0, M = 0, N = 0;
    };

    ShapeValues
    shape_values(const internal::RayleighPoles &poles,
                 const double                   sigma,
                 const bool                     need_n)
    {
      cplx J = 0, M = 0, N = 0;
      for (const PoleTerm &q : poles.terms)
        {
          const double ra  = std::sqrt(q.alpha);
          const bool   ray = (q.kind == 2);
          if (sigma > ra)
            {
              const TermValues v = term_values(q, sigma, poles.gamma, need_n);
              J +=
                q.coeff * (ray && sigma >= poles.gamma ? cplx(1.0) : 1.0 - v.S);
              if (ray)
                M += q.coeff * (sigma < poles.gamma ? -phi_of(q, sigma, v)
                                                    : cplx(1.0 / sigma));
              else
                M += q.coeff * (q.phi_inf - phi_of(q, sigma, v));
              if (need_n)
                {
                  if (ray)
                    {
                      // m(s) = -Phi(s) on (ra, gamma), 1/s beyond gamma.
                      const double     sg = std::min(sigma, poles.gamma);
                      const TermValues vg =
                        sg < sigma ? term_values(q, sg, poles.gamma, true) : v;
                      N += q.coeff * (-q.phi_ra * 0.5 * q.alpha -
                                      (psi_of(q, sg, vg) - q.psi_ra) +
                                      std::max(sigma - poles.gamma, 0.0));
                    }
                  else
                    {
                      const cplx m0 = q.phi_inf - q.phi_ra;
                      N +=
                        q.coeff * (m0 * 0.5 * q.alpha +
                                   q.phi_inf * 0.5 * (sigma * sigma - q.alpha) -
                                   (psi_of(q, sigma, v) - q.psi_ra));
                    }
                }
            }
          else
            {
              // sigma <= sqrt(alpha): the term is frozen at its value at ra.
              const cplx m = ray ? -q.phi_ra : q.phi_inf - q.phi_ra;
              M += q.coeff * m;
              if (need_n)
                N += q.coeff * m * 0.5 * sigma * sigma;
            }
        }
      ShapeValues out;
      out.J = -0.5 * M_PI * J.real();
      out.M = -0.5 * M_PI * M.real();
      out.N = -0.5 * M_PI * N.real();
      return out;
    }
  } // namespace

  // ------------------------------------------------------------------ Lamb3D
  Lamb3D::Lamb3D(const Material &material, const SurfaceLoad &load)
    : mat(material)
    , ld(load)
    , history(load.time_function, load.duration)
    , poles(
        (material.check(), material.mu / (material.lambda + 2.0 * material.mu)))
  {
    if (!std::isfinite(load.amplitude) || !std::isfinite(load.centre[0]) ||
        !std::isfinite(load.centre[1]) || !std::isfinite(load.half_width))
      throw std::invalid_argument("load: non-finite parameter");
    cp       = mat.p_wave_speed();
    cs       = mat.s_wave_speed();
    cr       = cs / poles.gamma;
    nu       = mat.poisson_ratio();
    j_static = M_PI / (4.0 * (1.0 - poles.k2));
    for (PoleTerm &q : poles.terms)
      {
        const double     ra = std::sqrt(q.alpha);
        const TermValues v  = term_values(q, ra, poles.gamma, true);
        q.phi_ra            = phi_of(q, ra, v);
        q.psi_ra            = psi_of(q, ra, v);
        q.p1_ra             = v.P1;
        q.phi_inf           = phi_infinity(q);
      }
    m_at_k = radial_primitive(poles.k);
  }

  double
  Lamb3D::heaviside_point_shape(const double tau) const
  {
    if (!(tau > poles.k))
      return 0.0;
    return shape_values(poles, tau, false).J;
  }

  double
  Lamb3D::pekeris_shape(const double tau)
  {
    // Pekeris (1955), vertical surface displacement for nu = 1/4, in the
    // normalisation u_down = P/(pi^2 mu r) J(tau):
    //   J = pi/32 [6 - sqrt3 (tau^2 - 1/4)^(-1/2)
    //             + sqrt(3 sqrt3 - 5) (tau^2 - (3 - sqrt3)/4)^(-1/2)
    //             - sqrt(3 sqrt3 + 5) (gamma^2 - tau^2)^(-1/2)]   1/sqrt3<tau<1
    //   J = pi/16 [6 - sqrt(3 sqrt3 + 5) (gamma^2 - tau^2)^(-1/2)] 1<tau<gamma
    //   J = 3 pi / 8                                               tau>gamma
    // with gamma^2 = (3 + sqrt3)/4.
    const double s3 = std::sqrt(3.0);
    const double g2 = (3.0 + s3) / 4.0;
    const double t2 = tau * tau;
    if (t2 <= 1.0 / 3.0)
      return 0.0;
    if (tau < 1.0)
      return M_PI / 32.0 *
             (6.0 - s3 / std::sqrt(t2 - 0.25) +
              std::sqrt(3.0 * s3 - 5.0) / std::sqrt(t2 - (3.0 - s3) / 4.0) -
              std::sqrt(3.0 * s3 + 5.0) / std::sqrt(g2 - t2));
    if (t2 < g2)
      return M_PI / 16.0 *
             (6.0 - std::sqrt(3.0 * s3 + 5.0) / std::sqrt(g2 - t2));
    return 3.0 * M_PI / 8.0;
  }

  double
  Lamb3D::heaviside_point_shape_quadrature(const double tau) const
  {
    // J(tau) = -int_{k2}^{tau^2} [sqrt(x-k2)(1-2x)^2 + H(x-1) 4x(x-k2)
    //           sqrt(x-1)] / (2 D(x) sqrt(tau^2 - x)) dx, PV at x_R,
    // in v = sqrt(tau^2 - x) (removes the 1/sqrt end point), with the
    // Rayleigh pole subtracted and integrated analytically.
    const double k2 = poles.k2, T2 = tau * tau;
    if (!(T2 > k2))
      return 0.0;
    auto D = [k2](double x) {
      return 1.0 - 8.0 * x + (24.0 - 16.0 * k2) * x * x -
             16.0 * (1.0 - k2) * x * x * x;
    };
    auto num = [k2](double x) {
      double n =
        std::sqrt(std::max(x - k2, 0.0)) * (1.0 - 2.0 * x) * (1.0 - 2.0 * x);
      if (x > 1.0)
        n += 4.0 * x * (x - k2) * std::sqrt(x - 1.0);
      return n;
    };
    const double        xr   = poles.x_r;
    auto                g    = [&](double x) { return num(x) / (2.0 * D(x)); };
    const double        vmax = std::sqrt(T2 - k2);
    std::vector<double> brk  = {0.0, vmax};
    if (T2 > 1.0)
      brk.push_back(std::sqrt(T2 - 1.0));
    double result = 0.0;
    if (T2 > xr)
      {
        const double vr = std::sqrt(T2 - xr);
        // D(x) = (x - xr) Dq(x) with Dq from synthetic division, so that
        // g - res/(x - xr) is a difference quotient of num / (2 Dq).
        const double d3 = -16.0 * (1.0 - k2), d2 = 24.0 - 16.0 * k2, d1 = -8.0;
        const double q2 = d3, q1 = d2 + xr * q2, q0 = d1 + xr * q1;
        auto         Dq  = [&](double x) { return (q2 * x + q1) * x + q0; };
        const double res = num(xr) / (2.0 * Dq(xr)); // g ~ res / (x - xr)
        auto         h   = [&](double v) {
          const double x = T2 - v * v;
          const double dx = (vr - v) * (vr + v); // = x - xr without rounding
          if (std::abs(dx) < 1e-12)
            return 0.0; // bounded integrand on a set of measure ~1e-12
          return (num(x) / (2.0 * Dq(x)) - res) / dx;
        };
        brk.push_back(vr);
        std::sort(brk.begin(), brk.end());
        for (std::size_t i = 0; i + 1 < brk.size(); ++i)
          result +=
            internal::integrate_adaptive(h, brk[i], brk[i + 1], 1e-14, 1e-13);
        // PV int_0^vmax res / ((vr - v)(vr + v)) dv
        result +=
          res / (2.0 * vr) * std::log(std::abs((vr + vmax) / (vr - vmax)));
      }
    else
      {
        std::sort(brk.begin(), brk.end());
        auto h = [&](double v) { return g(T2 - v * v); };
        for (std::size_t i = 0; i + 1 < brk.size(); ++i)
          result +=
            internal::integrate_adaptive(h, brk[i], brk[i + 1], 1e-14, 1e-13);
      }
    return -2.0 * result;
  }

  double
  Lamb3D::shape_integral(const double tau) const
  {
    if (!(tau > poles.k))
      return 0.0;
    cplx sum = 0;
    for (const PoleTerm &q : poles.terms)
      {
        const double ra = std::sqrt(q.alpha);
        if (!(tau > ra))
          continue;
        const TermValues v = term_values(q, tau, poles.gamma, true);
        sum += q.coeff * ((tau - ra) - (v.P1 - q.p1_ra));
      }
    return -0.5 * M_PI * sum.real();
  }

  double
  Lamb3D::shape_derivative(const double tau) const
  {
    if (!(tau > poles.k))
      return 0.0;
    cplx sum = 0;
    for (const PoleTerm &q : poles.terms)
      {
        const double ra = std::sqrt(q.alpha);
        if (!(tau > ra) || (q.kind == 2 && tau >= poles.gamma))
          continue;
        const TermValues v = term_values(q, tau, poles.gamma, false);
        sum -= q.coeff * v.S * tau / (q.c - tau * tau);
      }
    return -0.5 * M_PI * sum.real();
  }

  double
  Lamb3D::radial_primitive(const double sigma) const
  {
    return shape_values(poles, std::max(sigma, 1e-300), false).M;
  }

  double
  Lamb3D::radial_primitive_ramp(const double sigma) const
  {
    return shape_values(poles, std::max(sigma, 1e-300), true).N;
  }

  double
  Lamb3D::heaviside_point_z(const double r,
                            const double t,
                            const double P) const
  {
    if (!(t > 0.0))
      return 0.0;
    if (!(r > 0.0))
      throw std::invalid_argument("heaviside_point_z: r must be > 0");
    return -P / (M_PI * M_PI * mat.mu * r) * heaviside_point_shape(cs * t / r);
  }

  double
  Lamb3D::ramp_point_z(const double r, const double t, const double P) const
  {
    if (!(t > 0.0))
      return 0.0;
    if (!(r > 0.0))
      throw std::invalid_argument("ramp_point_z: r must be > 0");
    return -P / (M_PI * M_PI * mat.mu * cs) * shape_integral(cs * t / r);
  }

  double
  Lamb3D::impulse_point_z(const double r, const double t, const double P) const
  {
    if (!(t > 0.0))
      return 0.0;
    if (!(r > 0.0))
      throw std::invalid_argument("impulse_point_z: r must be > 0");
    return -P * cs / (M_PI * M_PI * mat.mu * r * r) *
           shape_derivative(cs * t / r);
  }

  double
  Lamb3D::static_point_z(const double r, const double P) const
  {
    return -(1.0 - nu) * P / (2.0 * M_PI * mat.mu * r);
  }

  void
  Lamb3D::corner_triangle(const double       a,
                          const double       theta_max,
                          const double       t,
                          const unsigned int n,
                          PatchResponse     &out,
                          const double       sign) const
  {
    // int_0^theta_max of the radial integrals out to rho = a / cos(theta):
    //   L = c_s t M(sigma), ramp = rho^2 N(sigma) / c_s,
    //   rate = c_s (M(sigma) - J(sigma)/sigma),  sigma = c_s t / rho;
    // split where rho crosses the R, S and P fronts (square-root or kink
    // behaviour there, removed by the clustering substitution).
    if (!(a > 0.0) || !(theta_max > 0.0) || !(t > 0.0))
      return;
    std::array<double, 5> brk;
    unsigned int          nb = 0;
    brk[nb++]                = 0.0;
    for (const double c : {cr, cs, cp})
      if (c * t > a)
        {
          const double th = std::acos(a / (c * t));
          if (th < theta_max && th > brk[nb - 1])
            brk[nb++] = th;
        }
    double theta_p = (cp * t > a) ? std::acos(a / (cp * t)) : 0.0;
    theta_p        = std::min(theta_p, theta_max);
    if (brk[nb - 1] < theta_p)
      brk[nb++] = theta_p;
    double      h = 0, rp = 0, rt = 0;
    const auto &rule = internal::gauss_legendre_01(n);
    for (unsigned int i = 0; i + 1 < nb; ++i)
      {
        const double lo = brk[i], w = brk[i + 1] - brk[i];
        for (const auto &q : rule)
          {
            const double      u     = q[0];
            const double      g     = u * u * (3.0 - 2.0 * u);
            const double      wt    = q[1] * 6.0 * u * (1.0 - u) * w;
            const double      th    = lo + w * g;
            const double      rho   = a / std::cos(th);
            const double      sigma = cs * t / rho;
            const ShapeValues s     = shape_values(poles, sigma, true);
            h += wt * cs * t * s.M;
            rp += wt * rho * rho * s.N / cs;
            rt += wt * cs * (s.M - s.J / sigma);
          }
      }
    // beyond the P front every radial integral is frozen
    const double rest = theta_max - theta_p;
    if (rest > 0.0)
      {
        h += rest * cs * t * m_at_k;
        rp += rest * cs * t * t * 0.5 * m_at_k;
        rt += rest * cs * m_at_k;
      }
    out.heaviside += sign * h;
    out.ramp += sign * rp;
    out.rate += sign * rt;
  }

  void
  Lamb3D::corner_rectangle(const double       a,
                           const double       b,
                           const double       t,
                           const unsigned int n,
                           PatchResponse     &out,
                           const double       sign) const
  {
    if (!(a > 0.0) || !(b > 0.0))
      return;
    corner_triangle(a, std::atan2(b, a), t, n, out, sign);
    corner_triangle(b, std::atan2(a, b), t, n, out, sign);
  }

  Lamb3D::PatchResponse
  Lamb3D::heaviside_patch(const double       x,
                          const double       y,
                          const double       t,
                          const double       p,
                          const unsigned int n_gauss) const
  {
    // The square as a signed sum of four rectangles with a corner at the
    // receiver (inclusion-exclusion): works inside, on and outside it.
    PatchResponse out;
    if (!(t > 0.0))
      return out;
    const double l    = ld.half_width;
    const double X[2] = {ld.centre[0] - l - x, ld.centre[0] + l - x};
    const double Y[2] = {ld.centre[1] - l - y, ld.centre[1] + l - y};
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        {
          const double s = ((i == j) ? 1.0 : -1.0) * (X[i] < 0 ? -1.0 : 1.0) *
                           (Y[j] < 0 ? -1.0 : 1.0);
          corner_rectangle(std::abs(X[i]), std::abs(Y[j]), t, n_gauss, out, s);
        }
    const double f = -p / (M_PI * M_PI * mat.mu);
    out.heaviside *= f;
    out.ramp *= f;
    out.rate *= f;
    return out;
  }

  double
  Lamb3D::heaviside_patch_cartesian(const double x,
                                    const double y,
                                    const double t,
                                    const double p,
                                    const double rel_tol) const
  {
    if (!(t > 0.0))
      return 0.0;
    const double l  = ld.half_width;
    const double x1 = ld.centre[0] - l - x, x2 = ld.centre[0] + l - x;
    const double y1 = ld.centre[1] - l - y, y2 = ld.centre[1] + l - y;
    const double fronts[3] = {cr * t, cs * t, cp * t};
    auto split = [](const std::vector<double> &pts, double lo, double hi) {
      std::vector<double> out = {lo, hi};
      for (double q : pts)
        if (q > lo && q < hi)
          out.push_back(q);
      std::sort(out.begin(), out.end());
      return out;
    };
    const double scale = p / (mat.mu * std::max(l, 1e-300));
    auto         inner = [&](double yy) {
      std::vector<double> pts = {0.0};
      for (double R : fronts)
        if (R > std::abs(yy))
          {
            const double xx = std::sqrt(R * R - yy * yy);
            pts.push_back(xx);
            pts.push_back(-xx);
          }
      const auto b   = split(pts, x1, x2);
      double     sum = 0.0;
      for (std::size_t i = 0; i + 1 < b.size(); ++i)
        sum += internal::integrate_adaptive(
          [&](double xx) {
            const double r = std::sqrt(xx * xx + yy * yy);
            return r > 0.0 ? heaviside_point_z(r, t, p) : 0.0;
          },
          b[i],
          b[i + 1],
          1e-3 * rel_tol * scale * l,
          rel_tol);
      return sum;
    };
    std::vector<double> pts = {0.0};
    for (double R : fronts)
      {
        pts.push_back(R);
        pts.push_back(-R);
      }
    const auto b   = split(pts, y1, y2);
    double     sum = 0.0;
    for (std::size_t i = 0; i + 1 < b.size(); ++i)
      sum += internal::integrate_adaptive(inner,
                                          b[i],
                                          b[i + 1],
                                          1e-3 * rel_tol * scale * l * l,
                                          rel_tol);
    return sum;
  }

  double
  Lamb3D::static_patch_z(const double x, const double y, const double p) const
  {
    // int over a rectangle with a corner at the receiver of 1/r dA
    //   = a asinh(b/a) + b asinh(a/b).
    auto K = [](double a, double b) {
      if (!(a > 0.0) || !(b > 0.0))
        return 0.0;
      return a * std::asinh(b / a) + b * std::asinh(a / b);
    };
    const double l    = ld.half_width;
    const double X[2] = {ld.centre[0] - l - x, ld.centre[0] + l - x};
    const double Y[2] = {ld.centre[1] - l - y, ld.centre[1] + l - y};
    double       sum  = 0.0;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        sum += ((i == j) ? 1.0 : -1.0) * (X[i] < 0 ? -1.0 : 1.0) *
               (Y[j] < 0 ? -1.0 : 1.0) * K(std::abs(X[i]), std::abs(Y[j]));
    return -(1.0 - nu) * p / (2.0 * M_PI * mat.mu) * sum;
  }

  double
  Lamb3D::displacement_z(const double x, const double y, const double t) const
  {
    return trace(x, y, {t}).displacement_z[0];
  }

  double
  Lamb3D::velocity_z(const double x, const double y, const double t) const
  {
    return trace(x, y, {t}).velocity_z[0];
  }

  Trace
  Lamb3D::trace(const double               x,
                const double               y,
                const std::vector<double> &times) const
  {
    // Nothing reaches the receiver before a P wave from the load's nearest
    // point: the traces are exactly zero there (the quadratures leave
    // round-off of 1e-17, which relative error measures would divide by).
    const double half_width = std::max(ld.half_width, 0.0); // <= 0: point
    const double first_arrival =
      std::hypot(std::max(0.0, std::abs(x - ld.centre[0]) - half_width),
                 std::max(0.0, std::abs(y - ld.centre[1]) - half_width)) /
      cp;
    Trace result = [&]() -> Trace {
      const double       A   = ld.amplitude;
      const double       T   = ld.duration;
      const bool         tri = (ld.time_function == TimeFunction::triangle);
      const TimeHistory &f   = history;
      if (ld.is_point_load() || tri)
        {
          Trace out;
          out.time = times;
          out.displacement_z.assign(times.size(), 0.0);
          out.velocity_z.assign(times.size(), 0.0);
          if (ld.is_point_load())
            {
              const double r = std::hypot(x - ld.centre[0], y - ld.centre[1]);
              if (!(r > 0.0))
                throw std::invalid_argument(
                  "Lamb3D: receiver at the point load");
              const std::vector<double> brk = {r / cp, r / cs, r / cr};
              auto Q = [&](double s) { return ramp_point_z(r, s); };
              for (std::size_t i = 0; i < times.size(); ++i)
                {
                  const double t = times[i];
                  if (tri)
                    {
                      // f'' = (2/T)[delta(t) - 2 delta(t - T/2) + delta(t - T)]
                      const double c = 2.0 / T;
                      out.displacement_z[i] =
                        A * c *
                        (ramp_point_z(r, t) -
                         2.0 * ramp_point_z(r, t - 0.5 * T) +
                         ramp_point_z(r, t - T));
                      out.velocity_z[i] =
                        A * c *
                        (heaviside_point_z(r, t) -
                         2.0 * heaviside_point_z(r, t - 0.5 * T) +
                         heaviside_point_z(r, t - T));
                      continue;
                    }
                  const double u =
                    f.value(0) * heaviside_point_z(r, t) +
                    f.derivative(0, 1) * ramp_point_z(r, t) +
                    internal::convolve_split(
                      [&](double s) { return f.derivative(s, 2); },
                      Q,
                      t,
                      brk,
                      f.effective_support_end(),
                      24);
                  const double v =
                    f.value(0) * impulse_point_z(r, t) +
                    f.derivative(0, 1) * heaviside_point_z(r, t) +
                    f.derivative(0, 2) * ramp_point_z(r, t) +
                    internal::convolve_split(
                      [&](double s) { return f.derivative(s, 3); },
                      Q,
                      t,
                      brk,
                      f.effective_support_end(),
                      24);
                  out.displacement_z[i] = A * u;
                  out.velocity_z[i]     = A * v;
                }
              return out;
            }
          // triangle on the patch: three patch evaluations per sample
          const double c = 2.0 / T;
          for (std::size_t i = 0; i < times.size(); ++i)
            {
              const double        t  = times[i];
              const PatchResponse r0 = heaviside_patch(x, y, t);
              const PatchResponse r1 = heaviside_patch(x, y, t - 0.5 * T);
              const PatchResponse r2 = heaviside_patch(x, y, t - T);
              out.displacement_z[i] =
                A * c * (r0.ramp - 2.0 * r1.ramp + r2.ramp);
              out.velocity_z[i] =
                A * c * (r0.heaviside - 2.0 * r1.heaviside + r2.heaviside);
            }
          return out;
        }
      return internal::smooth_pulse_trace(history,
                                          A,
                                          times,
                                          [this, x, y](double t) {
                                            return heaviside_patch(x, y, t);
                                          });
    }();
    internal::zero_before_first_arrival(result, first_arrival);
    return result;
  }
} // namespace elastosph::analytic
