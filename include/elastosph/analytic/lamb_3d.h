#ifndef elastosph_analytic_lamb_3d_h
#define elastosph_analytic_lamb_3d_h

#include <elastosph/analytic/time_function.h>

#include <array>
#include <complex>
#include <functional>
#include <vector>

/**
 * Exact solutions of Lamb's problem (a vertical load on the free surface of
 * an elastic half-space) at surface receivers; see doc/analytic.md for the
 * formulas, their references and how they were checked.
 *
 * Conventions (shared by the whole program): z points up, out of the body;
 * the half-space is z <= 0 and the free surface z = 0. The load is a
 * traction (0, 0, -A f(t)) pushing into the body, so the surface moves down
 * (u_z < 0) under it at late time. In 2D the coordinates are (x, y), y up.
 */
namespace elastosph::analytic
{
  /// Density and Lame constants of the homogeneous, isotropic body.
  struct Material
  {
    double rho    = 1.0;
    double lambda = 1.0;
    double mu     = 1.0;

    /// c_p = sqrt((lambda + 2 mu) / rho).
    double
    p_wave_speed() const;
    /// c_s = sqrt(mu / rho).
    double
    s_wave_speed() const;
    /// nu = lambda / (2 (lambda + mu)).
    double
    poisson_ratio() const;
    /// Throws std::invalid_argument unless rho, mu > 0 and 0 <= nu < 1/2.
    void
    check() const;
  };

  /**
   * Surface load: pressure of magnitude amplitude * f(t) on the square
   * |x - cx| <= l, |y - cy| <= l (3D) or the strip |x - cx| <= l (2D), or,
   * if half_width <= 0, a point (line) force of magnitude amplitude * f(t)
   * at the centre. Both push into the body.
   */
  struct SurfaceLoad
  {
    std::array<double, 2> centre        = {{0.0, 0.0}};
    double                half_width    = 0.5;
    double                amplitude     = 1.0;
    TimeFunction          time_function = TimeFunction::triangle;
    double                duration      = 2.0;

    /// True for a point (3D) or line (2D) load.
    bool
    is_point_load() const
    {
      return !(half_width > 0.0);
    }
  };

  /// Rayleigh wave speed: the root of the Rayleigh equation in (0, c_s).
  double
  rayleigh_speed(const Material &material);

  /// Reference trace at one receiver: times and vertical displacement and
  /// velocity (z up).
  struct Trace
  {
    std::vector<double> time;
    std::vector<double> displacement_z;
    std::vector<double> velocity_z;
  };

  namespace internal
  {
    /**
     * The poles of the rationalised Rayleigh function. With slownesses in
     * units of 1/c_s, x = slowness^2 and k2 = (c_s/c_p)^2,
     *   D(x) = (1 - 2x)^4 + 16 x^2 (x - k2) (1 - x)
     *        = 1 - 8x + (24 - 16 k2) x^2 - 16 (1 - k2) x^3,
     * whose roots are the Rayleigh root x_R = (c_s/c_R)^2 > 1 and two
     * spurious roots (real in (0, k2] or a complex pair). The partial
     * fractions (1 - 2x)^2 / D = sum A_i / (x - x_i) (lower limit alpha =
     * k2) and 4 x (x - k2) / D = sum B_i / (x - x_i) (alpha = 1) give the
     * six terms below; every closed form is a sum over them.
     */
    struct PoleTerm
    {
      std::complex<double> c;     ///< The root x_i.
      std::complex<double> coeff; ///< A_i or B_i.
      double               alpha; ///< k2 (A terms) or 1 (B terms).
      /// 0: real spurious root (c < alpha), 1: complex, 2: Rayleigh root.
      int kind;
      /// Constants of the closed forms at the lower limit sqrt(alpha) and at
      /// infinity (filled by the owning Lamb3D or Lamb2D constructor).
      std::complex<double> phi_ra = 0, psi_ra = 0, p1_ra = 0, phi_inf = 0;
    };

    /// Roots and partial-fraction terms for a given k2 = (c_s/c_p)^2.
    struct RayleighPoles
    {
      explicit RayleighPoles(double k2);
      double                  k2;
      double                  k;     ///< c_s / c_p.
      double                  x_r;   ///< (c_s/c_R)^2.
      double                  gamma; ///< c_s / c_R.
      std::array<PoleTerm, 6> terms;
    };

    /// Gauss-Legendre nodes and weights on [0, 1] for @p n points (cached).
    const std::vector<std::array<double, 2>> &
    gauss_legendre_01(unsigned int n);

    /**
     * Integral of @p f over [a, b] by n-point Gauss-Legendre after the
     * substitution x = a + (b - a) u^2 (3 - 2u), which removes square-root
     * (and inverse-square-root) endpoint singularities at both ends.
     */
    double
    integrate_clustered(const std::function<double(double)> &f,
                        double                               a,
                        double                               b,
                        unsigned int                         n);

    /**
     * Adaptive Gauss-Kronrod (7-15) with bisection, applied after the
     * clustering substitution of integrate_clustered on each subinterval;
     * stops when the estimated error is below max(abs_tol, rel_tol |I|).
     */
    double
    integrate_adaptive(const std::function<double(double)> &f,
                       double                               a,
                       double                               b,
                       double                               abs_tol,
                       double                               rel_tol,
                       unsigned int                         max_depth = 30);
    /// Zero the samples of @p trace before @p first_arrival (causality).
    void
    zero_before_first_arrival(Trace &trace, double first_arrival);
  } // namespace internal

  class Lamb3D;

  /**
   * Lamb's problem in 3D: vertical surface load on a half-space, vertical
   * displacement and velocity at surface receivers, any 0 <= nu < 1/2.
   *
   * Built on the Heaviside point-load response (Cagniard-de Hoop, in the
   * single-integral form of Mooney 1974 / Kausel 2013, integrated in closed
   * form by partial fractions over the roots of the Rayleigh function; for
   * nu = 1/4 it reduces to Pekeris 1955):
   *   u_z(r, t) = -P / (pi^2 mu r) J(tau),  tau = c_s t / r.
   * The square patch is integrated in polar coordinates around the receiver
   * with the radial integral in closed form, so only a smooth angular
   * quadrature remains (inside, on the edge of and outside the square).
   */
  class Lamb3D
  {
  public:
    /// Throws std::invalid_argument for an invalid material or load.
    Lamb3D(const Material &material, const SurfaceLoad &load);

    /// Dimensionless Heaviside response J(tau) (point load, surface).
    double
    heaviside_point_shape(double tau) const;
    /// Nu = 1/4 closed form of Pekeris (1955) for J(tau); independent of
    /// the general-nu code path (exact algebraic coefficients).
    static double
    pekeris_shape(double tau);
    /// J(tau) by direct numerical quadrature of the Cagniard-de Hoop
    /// integral (principal value at the Rayleigh pole); slow, for checks.
    double
    heaviside_point_shape_quadrature(double tau) const;

    /**
     * Vertical surface displacement (z up, so negative late) at distance
     * @p r from a point force of magnitude @p P (pushing down) switched on
     * at t = 0 and held (Heaviside): the Green's function G_H(r, t).
     */
    double
    heaviside_point_z(double r, double t, double P = 1.0) const;
    /// Its time integral: the response to the ramp load P t H(t).
    double
    ramp_point_z(double r, double t, double P = 1.0) const;
    /// Its time derivative: the impulse response (singular at c_R t = r).
    double
    impulse_point_z(double r, double t, double P = 1.0) const;
    /// Static Boussinesq limit -(1 - nu) P / (2 pi mu r).
    double
    static_point_z(double r, double P = 1.0) const;

    /**
     * Response at surface point (@p x, @p y) to the pressure @p p H(t) on
     * the load's square (patch-integrated Heaviside response), together
     * with its time integral (ramp) and time derivative.
     */
    struct PatchResponse
    {
      double heaviside = 0.0;
      double ramp      = 0.0;
      double rate      = 0.0;
    };
    /// Polar quadrature around the receiver with closed-form radial
    /// integrals; @p n_gauss points per smooth angular piece.
    PatchResponse
    heaviside_patch(double       x,
                    double       y,
                    double       t,
                    double       p       = 1.0,
                    unsigned int n_gauss = 32) const;
    /// Same Heaviside response by adaptive Cartesian quadrature of the
    /// point response over the square (independent check; slow).
    double
    heaviside_patch_cartesian(double x,
                              double y,
                              double t,
                              double p       = 1.0,
                              double rel_tol = 1e-10) const;
    /// Static limit of the patch response (Boussinesq integrated in closed
    /// form over the square; Love 1929).
    double
    static_patch_z(double x, double y, double p = 1.0) const;

    /// u_z at surface point (x, y) for the configured load. For more than a
    /// few times use trace(), which shares the work.
    double
    displacement_z(double x, double y, double t) const;
    /// v_z at surface point (x, y) for the configured load.
    double
    velocity_z(double x, double y, double t) const;
    /**
     * u_z and v_z at (x, y) for all @p times (any order). The triangle
     * needs three patch evaluations per sample; smooth pulses are
     * convolved numerically with the tabulated ramp response (see
     * doc/analytic.md).
     */
    Trace
    trace(double x, double y, const std::vector<double> &times) const;

    /// Arrival times of P, S and Rayleigh waves at distance r.
    double
    p_arrival(double r) const
    {
      return r / cp;
    }
    double
    s_arrival(double r) const
    {
      return r / cs;
    }
    double
    rayleigh_arrival(double r) const
    {
      return r / cr;
    }
    /// c_R.
    double
    rayleigh_speed() const
    {
      return cr;
    }
    const Material &
    material() const
    {
      return mat;
    }
    const SurfaceLoad &
    load() const
    {
      return ld;
    }

    /// M(s) = int_s^inf J(tau)/tau^2 dtau (exposed for tests).
    double
    radial_primitive(double sigma) const;
    /// N(s) = int_0^s s' M(s') ds' (exposed for tests).
    double
    radial_primitive_ramp(double sigma) const;

  private:
    double
    shape_integral(double tau) const; // int_0^tau J
    double
    shape_derivative(double tau) const; // J'
    void
    corner_rectangle(double         a,
                     double         b,
                     double         t,
                     unsigned int   n,
                     PatchResponse &out,
                     double         sign) const;
    void
    corner_triangle(double         a,
                    double         theta_max,
                    double         t,
                    unsigned int   n,
                    PatchResponse &out,
                    double         sign) const;

    Material                mat;
    SurfaceLoad             ld;
    TimeHistory             history;
    internal::RayleighPoles poles;
    double                  cp, cs, cr, nu;
    double                  j_static; ///< J(inf) = pi / (4 (1 - k2))
    double                  m_at_k;   ///< M(k)
  };
} // namespace elastosph::analytic

namespace elastosph::analytic::internal
{
  /// Convolution int_0^t g(t - s) Q(s) ds with Q continuous but with cusps
  /// at @p q_breaks; split there and into eighths of g's support.
  double
  convolve_split(const std::function<double(double)> &g,
                 const std::function<double(double)> &Q,
                 double                               t,
                 const std::vector<double>           &q_breaks,
                 double                               g_support_end,
                 unsigned int                         n);

  /// Trace for a smooth pulse from a Heaviside/ramp/rate response (patch
  /// or strip): tabulated ramp, cubic Hermite, cellwise Gauss convolution.
  Trace
  smooth_pulse_trace(
    const TimeHistory                                  &f,
    double                                              amplitude,
    const std::vector<double>                          &times,
    const std::function<Lamb3D::PatchResponse(double)> &response);
} // namespace elastosph::analytic::internal

#endif
