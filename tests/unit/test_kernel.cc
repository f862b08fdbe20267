// Kernels: normalisation and moments (eq. 2) by quadrature, gradient and
// Hessian against finite differences, the surface constant S (eq. 40).
#include <elastosph/sph/kernel.h>

#include <deal.II/base/quadrature_lib.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace elastosph;

namespace
{
  const KernelType all_kernels[] = {KernelType::cubic_spline,
                                    KernelType::quintic_spline,
                                    KernelType::wendland_c2,
                                    KernelType::wendland_c4};

  // Integral of g(x) W(x) over the support by a tensor Gauss rule on the
  // bounding cube, split into cells of size h/4 so the kernel's knots and
  // the support sphere are resolved. Returns {int W, int x_0^2 W};
  // @p gradient_moment is int x_0 dW/dx_0.
  template <int dim>
  std::pair<double, double>
  moments(const Kernel<dim> &kernel, double &gradient_moment)
  {
    const double            R  = kernel.support_radius();
    const unsigned int      n  = 24 * static_cast<unsigned int>(R + 0.5);
    const double            dx = 2 * R / n;
    const dealii::QGauss<1> g(4);
    double                  m0 = 0, m2 = 0;
    gradient_moment = 0;
    std::array<unsigned int, 3> c{};
    const unsigned int          n_cells = std::pow(n, dim);
    const unsigned int          n_q     = std::pow(g.size(), dim);
    for (unsigned int cell = 0; cell < n_cells; ++cell)
      for (unsigned int q = 0; q < n_q; ++q)
        {
          dealii::Tensor<1, dim> x;
          double                 w  = 1;
          unsigned int           rc = cell, rq = q;
          for (unsigned int d = 0; d < dim; ++d)
            {
              c[d] = rc % n;
              rc /= n;
              const unsigned int k = rq % g.size();
              rq /= g.size();
              x[d] = -R + (c[d] + g.point(k)[0]) * dx;
              w *= g.weight(k) * dx;
            }
          const double W = kernel.value(x.norm());
          m0 += w * W;
          m2 += w * x[0] * x[0] * W;
          gradient_moment += w * x[0] * kernel.gradient(x)[0];
        }
    return {m0, m2};
  }
} // namespace

template <int dim>
void
check_normalisation()
{
  for (const auto type : all_kernels)
    {
      const Kernel<dim> kernel(type, 0.7);
      double            g1 = 0;
      const auto        m  = moments(kernel, g1);
      // The quadrature does not resolve the curved support edge exactly;
      // the kernel vanishes there smoothly, so 1e-5 is ample.
      EXPECT_NEAR(m.first, 1.0, 1e-5) << to_string(type) << " dim " << dim;
      // By parts, int x_0 dW/dx_0 = -int W = -1: checks the gradient.
      EXPECT_NEAR(g1, -1.0, 1e-5) << to_string(type) << " dim " << dim;
      // The second moment against the radial integral (1 / dim) int r^2 W
      // over the ball (midpoint rule in r).
      const unsigned int n_r    = 20000;
      const double       dr     = kernel.support_radius() / n_r;
      double             radial = 0;
      for (unsigned int i = 0; i < n_r; ++i)
        {
          const double r = (i + 0.5) * dr;
          radial += (dim == 3 ? 4 * M_PI * r * r : 2 * M_PI * r) * r * r *
                    kernel.value(r) * dr / dim;
        }
      EXPECT_NEAR(m.second, radial, 1e-5 * radial)
        << to_string(type) << " dim " << dim;
    }
}

TEST(Kernel, NormalisedWithExactGradientAndSecondMoments2D)
{
  check_normalisation<2>();
}

TEST(Kernel, NormalisedWithExactGradientAndSecondMoments3D)
{
  check_normalisation<3>();
}

TEST(Kernel, PaperCubicSplineValues)
{
  // Eq. (38): W(0) = 1 / (pi h^3); W(h) = 1 / (4 pi h^3); W(2h) = 0.
  const double    h = 0.5;
  const Kernel<3> kernel(KernelType::cubic_spline, h);
  EXPECT_NEAR(kernel.value(0), 1 / (M_PI * h * h * h), 1e-12);
  EXPECT_NEAR(kernel.value(h), 0.25 / (M_PI * h * h * h), 1e-12);
  EXPECT_EQ(kernel.value(2 * h), 0.0);
  EXPECT_DOUBLE_EQ(kernel.support_radius(), 2 * h);
  // 2D normalisation 10 / (7 pi h^2).
  const Kernel<2> k2(KernelType::cubic_spline, h);
  EXPECT_NEAR(k2.value(0), 10 / (7 * M_PI * h * h), 1e-12);
}

TEST(Kernel, SurfaceConstant)
{
  // The paper's value for the 3D cubic spline: S = 10 h / 7.
  const double h = 0.37;
  EXPECT_NEAR(Kernel<3>(KernelType::cubic_spline, h).surface_constant(),
              10 * h / 7,
              1e-12);
  // Independent check for every kernel: S times a midpoint-rule integral
  // over the plane through the centre is 1.
  for (const auto type : all_kernels)
    {
      const Kernel<3> k3(type, h);
      const Kernel<2> k2(type, h);
      const unsigned  n      = 20000;
      const double    dr     = k3.support_radius() / n;
      double          plane3 = 0, line2 = 0;
      for (unsigned i = 0; i < n; ++i)
        {
          const double r = (i + 0.5) * dr;
          plane3 += 2 * M_PI * r * k3.value(r) * dr;
          line2 += 2 * k2.value(r) * dr;
        }
      EXPECT_NEAR(k3.surface_constant() * plane3, 1.0, 1e-7) << to_string(type);
      EXPECT_NEAR(k2.surface_constant() * line2, 1.0, 1e-7) << to_string(type);
    }
}

template <int dim>
void
check_derivatives()
{
  const double eps = 1e-5;
  for (const auto type : all_kernels)
    {
      const Kernel<dim> kernel(type, 0.5);
      // Points away from the knots (r = h, 2h) where W'' jumps.
      for (const double r : {0.13, 0.31, 0.62, 0.87, 1.21})
        {
          dealii::Tensor<1, dim> x;
          x[0] = 0.6 * r;
          x[1] = -0.8 * r * (dim == 2 ? 1.0 : 0.6);
          if (dim == 3)
            x[dim - 1] = 0.8 * r * 0.8;
          const auto g = kernel.gradient(x);
          const auto H = kernel.hessian(x);
          for (unsigned int i = 0; i < dim; ++i)
            {
              dealii::Tensor<1, dim> e;
              e[i] = eps;
              const double fd =
                (kernel.value((x + e).norm()) - kernel.value((x - e).norm())) /
                (2 * eps);
              EXPECT_NEAR(g[i], fd, 1e-6 * std::abs(kernel.value(0)))
                << to_string(type) << " r " << r;
              const auto gp = kernel.gradient(x + e);
              const auto gm = kernel.gradient(x - e);
              for (unsigned int j = 0; j < dim; ++j)
                EXPECT_NEAR(H[i][j],
                            (gp[j] - gm[j]) / (2 * eps),
                            1e-5 * std::abs(kernel.value(0)))
                  << to_string(type) << " r " << r;
            }
        }
      // The Hessian at the origin is W''(0) I, the limit of W'/r.
      const auto H0 = kernel.hessian(dealii::Tensor<1, dim>());
      EXPECT_NEAR(H0[0][0],
                  kernel.first_derivative(1e-7) / 1e-7,
                  1e-5 * std::abs(H0[0][0]));
      EXPECT_EQ(H0[0][1], 0.0);
    }
}

TEST(Kernel, DerivativesMatchFiniteDifferences2D)
{
  check_derivatives<2>();
}

TEST(Kernel, DerivativesMatchFiniteDifferences3D)
{
  check_derivatives<3>();
}
