#include <elastosph/analytic/lamb_2d.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace elastosph::analytic
{
  using cplx = std::complex<double>;

  namespace
  {
    using internal::PoleTerm;

    /**
     * Per-term closed forms at tau >= sqrt(alpha), with u = sqrt(1 -
     * alpha/tau^2), y = sqrt(tau^2 - alpha), d = sqrt(1 - alpha/c) and
     * beta = sqrt(c - alpha):
     *   Dt = d atanh(u/d),  Bt = beta atanh(y/beta),
     *   T2 = int sqrt(eta^2 - alpha)/(eta^2 - c) = acosh(tau/sqrt(alpha)) - Dt,
     *   Q  = int sqrt(tau^2 - alpha)/(tau (tau^2 - c))
     *      = (sqrt(alpha) atan(y/sqrt(alpha)) - Bt) / c.
     * Real spurious roots (c < alpha) turn atanh into atan; the Rayleigh
     * root takes the principal value (real part, log|.|).
     */
    struct Terms2
    {
      cplx   Dt, Bt, Q;
      double u, y;
    };

    Terms2
    terms2(const PoleTerm &q, const double tau)
    {
      Terms2       v;
      const double a = q.alpha;
      v.u            = std::sqrt(std::max(1.0 - a / (tau * tau), 0.0));
      v.y            = std::sqrt(std::max(tau * tau - a, 0.0));
      switch (q.kind)
        {
          case 0:
            {
              const double c  = q.c.real();
              const double dd = std::sqrt(std::max(a / c - 1.0, 0.0));
              const double bb = std::sqrt(std::max(a - c, 0.0));
              v.Dt            = dd > 0 ? dd * std::atan(v.u / dd) : 0.0;
              v.Bt            = bb > 0 ? bb * std::atan(v.y / bb) : 0.0;
              break;
            }
          case 1:
            {
              const cplx d = std::sqrt(1.0 - a / q.c);
              const cplx b = std::sqrt(q.c - a);
              v.Dt         = d * std::atanh(v.u / d);
              v.Bt         = b * std::atanh(v.y / b);
              break;
            }
          default:
            {
              const double c = q.c.real();
              const double d = std::sqrt(1.0 - a / c);
              const double b = std::sqrt(c - a);
              v.Dt = 0.5 * d * std::log(std::abs((d + v.u) / (d - v.u)));
              v.Bt = 0.5 * b * std::log(std::abs((b + v.y) / (b - v.y)));
            }
        }
      v.Q = (std::sqrt(a) * std::atan(v.y / std::sqrt(a)) - v.Bt) / q.c;
      return v;
    }

    cplx
    q_infinity(const PoleTerm &q)
    {
      const double a = q.alpha;
      switch (q.kind)
        {
          case 0:
            return M_PI / (2.0 * q.c.real()) *
                   (std::sqrt(a) - std::sqrt(std::max(a - q.c.real(), 0.0)));
          case 1:
            {
              const cplx   b = std::sqrt(q.c - a);
              const double s =
                (b.imag() > 0) ? 1.0 : (b.imag() < 0 ? -1.0 : 0.0);
              return M_PI / (2.0 * q.c) * (std::sqrt(a) + cplx(0, 1) * b * s);
            }
          default:
            return M_PI / (2.0 * q.c.real()) * std::sqrt(a);
        }
    }
  } // namespace

  Lamb2D::Lamb2D(const Material &material, const SurfaceLoad &load)
    : mat(material)
    , ld(load)
    , history(load.time_function, load.duration)
    , poles(
        (material.check(), material.mu / (material.lambda + 2.0 * material.mu)))
  {
    if (!std::isfinite(load.amplitude) || !std::isfinite(load.centre[0]) ||
        !std::isfinite(load.half_width))
      throw std::invalid_argument("load: non-finite parameter");
    cp = mat.p_wave_speed();
    cs = mat.s_wave_speed();
    cr = cs / poles.gamma;
    nu = mat.poisson_ratio();
    for (PoleTerm &q : poles.terms)
      q.phi_inf = q_infinity(q);
  }

  double
  Lamb2D::heaviside_line_shape(const double tau) const
  {
    if (!(tau > poles.k))
      return 0.0;
    cplx sum = 0;
    for (const PoleTerm &q : poles.terms)
      {
        const double ra = std::sqrt(q.alpha);
        if (!(tau > ra))
          continue;
        const Terms2 v = terms2(q, tau);
        sum += q.coeff * (std::acosh(tau / ra) - v.Dt);
      }
    return -sum.real();
  }

  double
  Lamb2D::shape_integral(const double tau) const
  {
    if (!(tau > poles.k))
      return 0.0;
    cplx sum = 0;
    for (const PoleTerm &q : poles.terms)
      {
        const double ra = std::sqrt(q.alpha);
        if (!(tau > ra))
          continue;
        const Terms2 v = terms2(q, tau);
        sum += q.coeff * (tau * std::acosh(tau / ra) - v.y - tau * v.Dt + v.Bt);
      }
    return -sum.real();
  }

  double
  Lamb2D::shape_derivative(const double tau) const
  {
    if (!(tau > poles.k))
      return 0.0;
    cplx sum = 0;
    for (const PoleTerm &q : poles.terms)
      {
        const double ra = std::sqrt(q.alpha);
        if (!(tau > ra))
          continue;
        sum += q.coeff * std::sqrt(tau * tau - q.alpha) / (tau * tau - q.c);
      }
    return -sum.real();
  }

  double
  Lamb2D::heaviside_line_shape_quadrature(const double tau) const
  {
    // F = -int_k^tau g(eta) d eta, g = [sqrt(x-k2)(1-2x)^2 + H(x-1) 4x(x-k2)
    // sqrt(x-1)] / D(x), x = eta^2; the Rayleigh pole is subtracted.
    const double k2 = poles.k2;
    if (!(tau > poles.k))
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
    const double xr = poles.x_r, g = poles.gamma;
    const double d3 = -16.0 * (1.0 - k2), d2 = 24.0 - 16.0 * k2, d1 = -8.0;
    const double q2 = d3, q1 = d2 + xr * q2, q0 = d1 + xr * q1;
    auto         Dq = [&](double x) { return (q2 * x + q1) * x + q0; };
    // near eta = g: num/D = num/((eta-g)(eta+g) Dq) ~ res/(eta - g)
    const double res = num(xr) / (2.0 * g * Dq(xr));
    auto         h   = [&](double e) {
      const double x = e * e;
      if (std::abs(e - g) < 1e-12)
        return 0.0;
      return (num(x) / ((e + g) * Dq(x)) - res) / (e - g);
    };
    (void)D;
    std::vector<double> b = {poles.k, tau};
    for (double p : {1.0, g})
      if (p > poles.k && p < tau)
        b.push_back(p);
    std::sort(b.begin(), b.end());
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < b.size(); ++i)
      sum += internal::integrate_adaptive(h, b[i], b[i + 1], 1e-14, 1e-13);
    sum += res * std::log(std::abs((tau - g) / (poles.k - g)));
    return -sum;
  }

  double
  Lamb2D::radial_primitive(const double sigma) const
  {
    // M2 = F(s)/s + int_s^inf F'(tau)/tau dtau, term by term.
    const double s   = std::max(sigma, 1e-300);
    cplx         sum = 0;
    for (const PoleTerm &q : poles.terms)
      {
        const double ra = std::sqrt(q.alpha);
        const cplx   Qs = (s > ra) ? terms2(q, s).Q : cplx(0.0);
        sum += q.coeff * (q.phi_inf - Qs);
      }
    return heaviside_line_shape(s) / s - sum.real();
  }

  double
  Lamb2D::radial_primitive_ramp(const double sigma) const
  {
    // N2 = int_0^s F - sum C { Qinf s^2/2 - [s > ra] (s^2 Q/2 - (y - Bt)/2) }
    const double s   = std::max(sigma, 0.0);
    cplx         sum = 0;
    for (const PoleTerm &q : poles.terms)
      {
        const double ra = std::sqrt(q.alpha);
        cplx         c  = q.phi_inf * 0.5 * s * s;
        if (s > ra)
          {
            const Terms2 v = terms2(q, s);
            c -= 0.5 * s * s * v.Q - 0.5 * (v.y - v.Bt);
          }
        sum += q.coeff * c;
      }
    return shape_integral(s) - sum.real();
  }

  double
  Lamb2D::heaviside_line_z(const double r, const double t, const double P) const
  {
    if (!(t > 0.0))
      return 0.0;
    if (!(r > 0.0))
      throw std::invalid_argument("heaviside_line_z: r must be > 0");
    return -P / (M_PI * mat.mu) * heaviside_line_shape(cs * t / r);
  }

  double
  Lamb2D::ramp_line_z(const double r, const double t, const double P) const
  {
    if (!(t > 0.0))
      return 0.0;
    if (!(r > 0.0))
      throw std::invalid_argument("ramp_line_z: r must be > 0");
    return -P * r / (M_PI * mat.mu * cs) * shape_integral(cs * t / r);
  }

  double
  Lamb2D::impulse_line_z(const double r, const double t, const double P) const
  {
    if (!(t > 0.0))
      return 0.0;
    if (!(r > 0.0))
      throw std::invalid_argument("impulse_line_z: r must be > 0");
    return -P * cs / (M_PI * mat.mu * r) * shape_derivative(cs * t / r);
  }

  Lamb3D::PatchResponse
  Lamb2D::heaviside_strip(const double x, const double t, const double p) const
  {
    Lamb3D::PatchResponse out;
    if (!(t > 0.0))
      return out;
    // int_0^X u(x') dx' = -(p/(pi mu)) c_s t M2(c_s t / X) and its ramp
    // (X^2/c_s) N2 and rate c_s (M2 - F/sigma); strip = sum of two sides.
    const double l    = ld.half_width;
    const double X[2] = {ld.centre[0] - l - x, ld.centre[0] + l - x};
    for (int i = 0; i < 2; ++i)
      {
        const double a = std::abs(X[i]);
        if (!(a > 0.0))
          continue;
        const double sgn   = (i == 1 ? 1.0 : -1.0) * (X[i] < 0 ? -1.0 : 1.0);
        const double sigma = cs * t / a;
        const double M2    = radial_primitive(sigma);
        out.heaviside += sgn * cs * t * M2;
        out.ramp += sgn * a * a / cs * radial_primitive_ramp(sigma);
        out.rate += sgn * cs * (M2 - heaviside_line_shape(sigma) / sigma);
      }
    const double f = -p / (M_PI * mat.mu);
    out.heaviside *= f;
    out.ramp *= f;
    out.rate *= f;
    return out;
  }

  double
  Lamb2D::heaviside_strip_quadrature(const double x,
                                     const double t,
                                     const double p) const
  {
    if (!(t > 0.0))
      return 0.0;
    const double        l  = ld.half_width;
    const double        x1 = ld.centre[0] - l - x, x2 = ld.centre[0] + l - x;
    std::vector<double> b = {x1, x2};
    for (double c : {0.0, cr * t, -cr * t, cs * t, -cs * t, cp * t, -cp * t})
      if (c > x1 && c < x2)
        b.push_back(c);
    std::sort(b.begin(), b.end());
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < b.size(); ++i)
      sum += internal::integrate_adaptive(
        [&](double xx) {
          return xx != 0.0 ? heaviside_line_z(std::abs(xx), t, p) : 0.0;
        },
        b[i],
        b[i + 1],
        1e-15,
        1e-12);
    return sum;
  }

  double
  Lamb2D::displacement_z(const double x, const double t) const
  {
    return trace(x, {t}).displacement_z[0];
  }

  double
  Lamb2D::velocity_z(const double x, const double t) const
  {
    return trace(x, {t}).velocity_z[0];
  }

  Trace
  Lamb2D::trace(const double x, const std::vector<double> &times) const
  {
    // Nothing reaches the receiver before a P wave from the load's nearest
    // point: the traces are exactly zero there (the quadratures leave
    // round-off of 1e-17, which relative error measures would divide by).
    const double first_arrival =
      std::max(0.0, std::abs(x - ld.centre[0]) - std::max(ld.half_width, 0.0)) /
      cp;
    Trace result = [&]() -> Trace {
      Trace out;
      out.time = times;
      out.displacement_z.assign(times.size(), 0.0);
      out.velocity_z.assign(times.size(), 0.0);
      const double       A = ld.amplitude, T = ld.duration;
      const TimeHistory &f     = history;
      const bool         point = ld.is_point_load();
      const double       r     = std::abs(x - ld.centre[0]);
      if (point && !(r > 0.0))
        throw std::invalid_argument("Lamb2D: receiver at the line load");
      auto H = [&](double t) {
        return point ? heaviside_line_z(r, t) : heaviside_strip(x, t).heaviside;
      };
      auto Rm = [&](double t) {
        return point ? ramp_line_z(r, t) : heaviside_strip(x, t).ramp;
      };
      auto Rt = [&](double t) {
        return point ? impulse_line_z(r, t) : heaviside_strip(x, t).rate;
      };
      std::vector<double> brk;
      {
        std::vector<double> d = {r};
        if (!point)
          d = {std::abs(ld.centre[0] - ld.half_width - x),
               std::abs(ld.centre[0] + ld.half_width - x)};
        for (double dd : d)
          for (double c : {cp, cs, cr})
            brk.push_back(dd / c);
      }
      if (!point && ld.time_function != TimeFunction::triangle)
        return internal::smooth_pulse_trace(f, A, times, [this, x](double t) {
          return heaviside_strip(x, t);
        });
      for (std::size_t i = 0; i < times.size(); ++i)
        {
          const double t = times[i];
          if (ld.time_function == TimeFunction::triangle)
            {
              const double c = 2.0 / T;
              out.displacement_z[i] =
                A * c * (Rm(t) - 2.0 * Rm(t - 0.5 * T) + Rm(t - T));
              out.velocity_z[i] =
                A * c * (H(t) - 2.0 * H(t - 0.5 * T) + H(t - T));
              continue;
            }
          const double u =
            f.value(0) * H(t) + f.derivative(0, 1) * Rm(t) +
            internal::convolve_split([&](
                                       double s) { return f.derivative(s, 2); },
                                     Rm,
                                     t,
                                     brk,
                                     f.effective_support_end(),
                                     24);
          const double v =
            f.value(0) * Rt(t) + f.derivative(0, 1) * H(t) +
            f.derivative(0, 2) * Rm(t) +
            internal::convolve_split([&](
                                       double s) { return f.derivative(s, 3); },
                                     Rm,
                                     t,
                                     brk,
                                     f.effective_support_end(),
                                     24);
          out.displacement_z[i] = A * u;
          out.velocity_z[i]     = A * v;
        }
      return out;
    }();
    internal::zero_before_first_arrival(result, first_arrival);
    return result;
  }
} // namespace elastosph::analytic
