// The classic weak-form SPH baseline (Scheme = weak form): patch tests of
// the corrected gradient and the adjoint divergence, symmetry and the
// energy identity, the probed matrix, the step bound, the nodal load and a
// short Lamb run against the exact solution.
#include <elastosph/analysis/lamb_reference.h>
#include <elastosph/analysis/stability_analyzer.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/boundary/surface_load.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/sph/kernel.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/sph_solver.h>
#include <elastosph/sph/weak_form_operator.h>

#include "sph_test_tools.h"
#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <random>
#include <sstream>

using namespace elastosph;

namespace
{

  template <int dim>
  struct WeakSetup
  {
    Scene                                   scene;
    std::unique_ptr<Domain<dim>>            domain;
    std::unique_ptr<SPHDiscretization<dim>> disc;
    std::unique_ptr<WeakFormOperator<dim>>  op;

    // A free box [0, cells]^dim at spacing 1, h = 1 (cubic spline, R = 2),
    // lambda = mu = 1 unless @p material_lines say otherwise.
    explicit WeakSetup(const unsigned int cells, const std::string &sph = "")
      : scene(elastosph_test::free_box(dim,
                                       cells,
                                       " set Scheme = weak form\n" + sph))
    {
      scene.material.lame_lambda = 2.0; // lambda != mu: both terms seen
      scene.material.lame_mu     = 1.0;
      domain                     = std::make_unique<Domain<dim>>(scene);
      disc =
        std::make_unique<SPHDiscretization<dim>>(scene,
                                                 *domain,
                                                 generate_particles(scene,
                                                                    *domain));
      op = std::make_unique<WeakFormOperator<dim>>(*disc, scene.material);
    }

    unsigned int
    n() const
    {
      return disc->n_particles();
    }
    const dealii::Point<dim> &
    x(const unsigned int a) const
    {
      return disc->particles().position[a];
    }
    double
    V(const unsigned int a) const
    {
      return disc->volume()[a];
    }
    // Is a at least @p margin from every face?
    bool
    interior(const unsigned int a, const double margin) const
    {
      for (unsigned int d = 0; d < dim; ++d)
        if (x(a)[d] < domain->lower()[d] + margin - 1e-12 ||
            x(a)[d] > domain->upper()[d] - margin + 1e-12)
          return false;
      return true;
    }
    std::vector<double>
    field(const std::function<double(const dealii::Point<dim> &, unsigned)> &f)
      const
    {
      std::vector<double> u(n() * dim);
      for (unsigned int a = 0; a < n(); ++a)
        for (unsigned int d = 0; d < dim; ++d)
          u[a * dim + d] = f(x(a), d);
      return u;
    }
    std::vector<double>
    apply(const std::vector<double> &u) const
    {
      std::vector<double> Lu(u.size());
      op->vmult(Lu, u);
      return Lu;
    }
    std::vector<double>
    random(const unsigned int seed) const
    {
      std::mt19937                           rng(seed);
      std::uniform_real_distribution<double> dist(-1.0, 1.0);
      std::vector<double>                    u(n() * dim);
      for (auto &v : u)
        v = dist(rng);
      return u;
    }
    // sum_a V_a u_a . w_a
    double
    dot(const std::vector<double> &u, const std::vector<double> &w) const
    {
      double s = 0;
      for (unsigned int a = 0; a < n(); ++a)
        for (unsigned int d = 0; d < dim; ++d)
          s += V(a) * u[a * dim + d] * w[a * dim + d];
      return s;
    }
  };

  // A general affine field u = A x + c.
  template <int dim>
  double
  affine(const dealii::Point<dim> &x, const unsigned int i)
  {
    double v = 0.3 * i - 0.1;
    for (unsigned int j = 0; j < dim; ++j)
      v += (0.2 + 0.1 * i - 0.15 * j + (i == j ? 0.4 : 0.0)) * x[j];
    return v;
  }

  template <int dim>
  void
  check_linear(const unsigned int cells)
  {
    const WeakSetup<dim> s(cells);
    const auto           u = s.field(affine<dim>);
    // The corrected gradient is exact at every particle.
    const auto G    = s.op->gradient(u);
    double     gerr = 0;
    for (unsigned int a = 0; a < s.n(); ++a)
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = 0; j < dim; ++j)
          {
            const double exact = 0.2 + 0.1 * i - 0.15 * j + (i == j ? 0.4 : 0);
            gerr =
              std::max(gerr, std::abs(G[a * dim * dim + i * dim + j] - exact));
          }
    EXPECT_LT(gerr, 1e-12);

    // Constant stress: no force wherever the two-hop stencil (2R = 4) is
    // complete. Near the free surface the force is the traction that a
    // stressed body needs there (natural boundary), not zero.
    dealii::Tensor<2, dim> eps, sigma;
    double                 tr = 0;
    for (unsigned int i = 0; i < dim; ++i)
      for (unsigned int j = 0; j < dim; ++j)
        eps[i][j] = 0.5 * ((0.2 + 0.1 * i - 0.15 * j + (i == j ? 0.4 : 0)) +
                           (0.2 + 0.1 * j - 0.15 * i + (i == j ? 0.4 : 0)));
    tr = dealii::trace(eps);
    for (unsigned int i = 0; i < dim; ++i)
      for (unsigned int j = 0; j < dim; ++j)
        sigma[i][j] = 2.0 * s.scene.material.lame_mu * eps[i][j] +
                      (i == j ? s.scene.material.lame_lambda * tr : 0.0);
    const auto   Lu           = s.apply(u);
    double       interior_max = 0, boundary_max = 0;
    unsigned int n_interior = 0;
    for (unsigned int a = 0; a < s.n(); ++a)
      for (unsigned int d = 0; d < dim; ++d)
        if (s.interior(a, 4.0))
          {
            interior_max = std::max(interior_max, std::abs(Lu[a * dim + d]));
            n_interior += d == 0;
          }
        else
          boundary_max = std::max(boundary_max, std::abs(Lu[a * dim + d]));
    EXPECT_GT(n_interior, 0u);
    EXPECT_LT(interior_max, 1e-12);
    EXPECT_GT(boundary_max, 0.1); // the surface traction, spread by W

    // The discrete divergence theorem, over all particles: the boundary
    // forces are the surface tractions in the sense of their first moments,
    // sum_c V_c (L u)_c = 0 and sum_c V_c x_cj (L u)_ci = -|Omega| sigma_ij.
    double volume = 0;
    for (unsigned int a = 0; a < s.n(); ++a)
      volume += s.V(a);
    EXPECT_NEAR(volume, std::pow(double(cells), dim), 1e-10);
    for (unsigned int i = 0; i < dim; ++i)
      {
        double total = 0;
        for (unsigned int a = 0; a < s.n(); ++a)
          total += s.V(a) * Lu[a * dim + i];
        EXPECT_NEAR(total, 0.0, 1e-10);
        for (unsigned int j = 0; j < dim; ++j)
          {
            double moment = 0;
            for (unsigned int a = 0; a < s.n(); ++a)
              moment += s.V(a) * s.x(a)[j] * Lu[a * dim + i];
            EXPECT_NEAR(moment, -volume * sigma[i][j], 1e-9 * volume);
          }
      }
  }

  template <int dim>
  void
  check_rotation(const unsigned int cells)
  {
    const WeakSetup<dim> s(cells);
    // u = c + W x, W antisymmetric: no strain, no force anywhere.
    const auto u   = s.field([](const dealii::Point<dim> &x, unsigned int i) {
      double W[3][3] = {{0, 0.3, -0.2}, {-0.3, 0, 0.5}, {0.2, -0.5, 0}};
      double v       = 0.7 - 0.2 * i;
      for (unsigned int j = 0; j < dim; ++j)
        v += W[i][j] * x[j];
      return v;
    });
    const auto Lu  = s.apply(u);
    double     err = 0;
    for (const double f : Lu)
      err = std::max(err, std::abs(f));
    EXPECT_LT(err, 1e-12);
  }

  template <int dim>
  void
  check_quadratic(const unsigned int cells)
  {
    const WeakSetup<dim> s(cells);
    const double         lambda = s.scene.material.lame_lambda,
                 mu             = s.scene.material.lame_mu;
    // u_i = 1/2 x^T H_i x, H_i symmetric: div sigma is constant,
    // (div sigma)_i = mu sum_j H_i,jj + (lambda + mu) sum_j H_j,ij.
    std::array<dealii::Tensor<2, dim>, dim> H;
    for (unsigned int i = 0; i < dim; ++i)
      for (unsigned int j = 0; j < dim; ++j)
        for (unsigned int k = 0; k < dim; ++k)
          H[i][j][k] = 0.1 * (1 + i) + 0.05 * (j + k) + (j == k ? 0.2 * j : 0);
    const auto u   = s.field([&](const dealii::Point<dim> &x, unsigned int i) {
      return 0.5 * (x * (H[i] * x)) + 0.1 * x[0];
    });
    const auto Lu  = s.apply(u);
    double     err = 0, scale = 0;
    unsigned   n_interior = 0;
    for (unsigned int a = 0; a < s.n(); ++a)
      if (s.interior(a, 4.0))
        {
          ++n_interior;
          for (unsigned int i = 0; i < dim; ++i)
            {
              double exact = 0;
              for (unsigned int j = 0; j < dim; ++j)
                exact += mu * H[i][j][j] + (lambda + mu) * H[j][i][j];
              err   = std::max(err, std::abs(Lu[a * dim + i] - exact));
              scale = std::max(scale, std::abs(exact));
            }
        }
    EXPECT_GT(n_interior, 0u);
    EXPECT_GT(scale, 0.5);
    EXPECT_LT(err, 1e-11 * scale);
  }

  template <int dim>
  void
  check_symmetry_and_energy(const unsigned int cells)
  {
    const WeakSetup<dim> s(cells);
    const auto           u = s.random(1), v = s.random(2);
    const auto           Lu = s.apply(u), Lv = s.apply(v);
    const double         uLv = s.dot(u, Lv), vLu = s.dot(v, Lu);
    EXPECT_LT(std::abs(uLv - vLu), 1e-12 * std::abs(uLv));

    // -sum V u . L u = sum V eps : sigma (and it is positive).
    const auto G      = s.op->gradient(u);
    double     energy = 0;
    for (unsigned int a = 0; a < s.n(); ++a)
      {
        dealii::Tensor<2, dim> eps;
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            eps[i][j] = 0.5 * (G[a * dim * dim + i * dim + j] +
                               G[a * dim * dim + j * dim + i]);
        const double tr = dealii::trace(eps);
        energy += s.V(a) * (2 * s.scene.material.lame_mu *
                              dealii::scalar_product(eps, eps) +
                            s.scene.material.lame_lambda * tr * tr);
      }
    EXPECT_GT(energy, 0);
    EXPECT_NEAR(-s.dot(u, Lu), energy, 1e-12 * energy);

    // The probed block matrix applies as the operator does and is
    // V-symmetric block by block: V_a L_ab = (V_b L_ba)^T.
    const auto          M = assemble_operator<dim>(*s.op);
    std::vector<double> Mu(u.size());
    M.vmult(Mu, u);
    double diff = 0, ref = 0;
    for (unsigned int i = 0; i < u.size(); ++i)
      {
        diff = std::max(diff, std::abs(Mu[i] - Lu[i]));
        ref  = std::max(ref, std::abs(Lu[i]));
      }
    EXPECT_LT(diff, 1e-12 * ref);
    double asym = 0, big = 0;
    for (unsigned int a = 0; a < s.n(); ++a)
      for (unsigned int k = M.row_start[a]; k < M.row_start[a + 1]; ++k)
        {
          const unsigned int b = M.col[k];
          const long         t = M.find(b, a);
          ASSERT_GE(t, 0);
          for (unsigned int i = 0; i < dim; ++i)
            for (unsigned int j = 0; j < dim; ++j)
              {
                const double x = s.V(a) * M.block(k)[i * dim + j];
                asym           = std::max(asym,
                                std::abs(x - s.V(b) * M.block(t)[j * dim + i]));
                big            = std::max(big, std::abs(x));
              }
        }
    EXPECT_LT(asym, 1e-13 * big);
  }
} // namespace

TEST(SPHWeakForm, LinearDisplacementGradientExactAndNoInteriorForce2D)
{
  check_linear<2>(12);
}
TEST(SPHWeakForm, LinearDisplacementGradientExactAndNoInteriorForce3D)
{
  check_linear<3>(9);
}
TEST(SPHWeakForm, RigidRotationNoForce)
{
  check_rotation<2>(8);
  check_rotation<3>(6);
}
TEST(SPHWeakForm, QuadraticDisplacementExactDivergenceInterior)
{
  check_quadratic<2>(12);
  check_quadratic<3>(10);
}
TEST(SPHWeakForm, SymmetryEnergyIdentityAndProbedMatrix)
{
  check_symmetry_and_energy<2>(8);
  check_symmetry_and_energy<3>(6);
}

TEST(SPHWeakForm, HourglassModeHasNoStrainInTheInterior)
{
  // The weak form's well-known zero-energy mode: the checkerboard
  // u = (-1)^(i+j+k) e_0 has zero corrected gradient wherever the stencil
  // is symmetric (sum_b V_b (u_b - u_a) g_ab is odd in the offset).
  const WeakSetup<3> s(8);
  const auto         u   = s.field([](const dealii::Point<3> &x, unsigned d) {
    const long p = std::lround(x[0] + x[1] + x[2]);
    return d == 0 ? (p % 2 == 0 ? 1.0 : -1.0) : 0.0;
  });
  const auto         G   = s.op->gradient(u);
  double             max = 0;
  for (unsigned int a = 0; a < s.n(); ++a)
    if (s.interior(a, 2.0))
      for (unsigned int i = 0; i < 9; ++i)
        max = std::max(max, std::abs(G[a * 9 + i]));
  EXPECT_LT(max, 1e-13);
}

TEST(SPHWeakForm, StepBoundEstimateMatchesSpectrum)
{
  // A free 7 x 7 x 7 box: the solver's Lanczos estimate against the dense
  // spectrum of the probed matrix (V-symmetric, so V^1/2 (-L) V^-1/2 is
  // symmetric and its eigenvalues are those of -L).
  const Scene box = elastosph_test::free_box(
    3,
    6,
    " set Scheme = weak form\n set Filter coefficient = 0\n");
  const Domain<3>       domain(box);
  const SPHSolver<3>    solver(box, domain);
  const auto            M = assemble_operator<3>(solver.spatial_operator());
  const auto           &V = solver.discretization().volume();
  const unsigned int    n = solver.discretization().n_particles() * 3;
  const Eigen::MatrixXd A =
    elastosph_test::volume_scaled_dense<3>(M, V, box.material.density);
  EXPECT_LT((A - A.transpose()).norm(), 1e-12 * A.norm());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(
    0.5 * (A + A.transpose()),
    Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(n - 1);
  std::cout << "[measured] weak form, free 7^3 box: lambda_max " << lmax
            << " (solver estimate " << solver.largest_eigenvalue()
            << "), lambda_min " << lmin << "\n";
  // Exactly the 6 rigid-body modes at zero: on a finite box the boundary
  // rows restrain the interior's hourglass modes (measured: the smallest
  // non-zero eigenvalue is 1.2 % of the maximum, none lies between).
  unsigned int n_zero = 0, n_soft = 0;
  for (unsigned int i = 0; i < n; ++i)
    {
      n_zero += es.eigenvalues()(i) < 1e-10 * lmax;
      n_soft += es.eigenvalues()(i) < 1e-2 * lmax;
    }
  std::cout << "[measured] weak form, free 7^3 box: " << n_zero
            << " zero eigenvalues, " << n_soft
            << " below 1 % of lambda_max, smallest non-zero "
            << es.eigenvalues()(6) / lmax << " of lambda_max\n";
  EXPECT_EQ(n_zero, 6u);
  // Negative semidefinite: no eigenvalue of -L below round-off.
  EXPECT_GT(lmin, -1e-10 * lmax);
  // Lanczos in the volume inner product: Ritz value plus residual, an
  // upper bound that stops at a residual of 1e-2 of the Ritz value.
  EXPECT_GE(solver.largest_eigenvalue(), lmax * (1 - 1e-9));
  EXPECT_LE(solver.largest_eigenvalue(), lmax * (1 + 1.01e-2));
  EXPECT_LT(solver.time_step(), 0.91 * 2 / std::sqrt(lmax));
}

TEST(SPHWeakForm, NodalLoadHasTheExactTotalForce)
{
  const Scene scene = elastosph_test::paper_scene(
    "subsection SPH\n set Scheme = weak form\nend\n");
  const Domain<3>            domain(scene);
  const SPHDiscretization<3> disc(scene,
                                  domain,
                                  generate_particles(scene, domain));
  EXPECT_EQ(disc.particles().n_virtual(), 0u);
  const SurfaceLoad<3> load(scene, disc);
  const double         t  = 1.0; // the triangle's peak
  const auto           Fp = load.total_patch_force(t);
  const auto           Fa = load.total_particle_force(t);
  // The square |x|, |y| <= 0.5 with unit amplitude pushes with force 1.
  EXPECT_NEAR(Fp[2], -1.0, 1e-12);
  EXPECT_NEAR((Fa - Fp).norm(), 0.0, 1e-12);

  // Why not the consistent scheme's kernel-spread weights W_ab A_p (same
  // lumped volumes and areas): L transmits no net force, and those weights
  // deliver only part of the force to the momentum.
  const Scene consistent = elastosph_test::paper_scene(
    "subsection SPH\n set Scheme = consistent\nend\n");
  const SPHDiscretization<3> cdisc(consistent,
                                   domain,
                                   generate_particles(consistent, domain));
  const SurfaceLoad<3>       spread(consistent, cdisc);
  const double               share = -spread.total_particle_force(t)[2];
  // Each patch's force reaches the particles with sum_a V_a W_ap: the face
  // layer with V = s^3 / 2, the layers below with s^3, i.e. half the
  // cubic spline's full lattice sum (h = s), by the symmetry of the layers.
  const Kernel<3> kernel(KernelType::cubic_spline, 1.0);
  double          lattice_sum = 0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k)
        lattice_sum += kernel.value(std::sqrt(i * i + j * j + k * k));
  std::cout << "[measured] Lamb load at spacing 0.5: sum V F = 1 (nodal), "
            << share << " (kernel-spread weights W_ab A_p; half the lattice "
            << "sum: " << 0.5 * lattice_sum << ")\n";
  EXPECT_NEAR(share, 0.5 * lattice_sum, 1e-9);
}

TEST(SPHWeakForm, AblationEntriesAreRejected)
{
  try
    {
      elastosph_test::free_box(3,
                               4,
                               " set Scheme = weak form\n"
                               " set Kernel correction = false\n");
      FAIL() << "no error";
    }
  catch (const InputError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("Kernel correction"), std::string::npos) << what;
      EXPECT_NE(what.find("weak form"), std::string::npos) << what;
    }
}

TEST(SPHWeakForm, AnalyzerWorksMatrixFree)
{
  // --analyze on the weak form, whose operator exists only as
  // applications (no assembled matrix): the box rows are probed from them.
  // The symmetric semidefinite operator has no growing mode on a free box.
  Scene scene = elastosph_test::free_box(2, 8, " set Scheme = weak form\n");
  StabilityOptions options;
  options.runs = false;
  std::ostringstream log;
  const auto         report = analyze_stability<2>(scene, options, log);
  ASSERT_GE(report.stability.size(), 3u);
  EXPECT_EQ(report.stability[0].method, "sph");
  EXPECT_EQ(report.stability[0].growing_modes, 0u) << log.str();
  unsigned int n_boxes = 0;
  for (const auto &row : report.stability)
    if (row.method.rfind("sph_box", 0) == 0)
      {
        ++n_boxes;
        EXPECT_EQ(row.growing_modes, 0u) << row.method << "\n" << log.str();
        EXPECT_TRUE(std::isfinite(row.dt_max));
      }
  EXPECT_EQ(n_boxes, 2u) << log.str(); // sph_box_free, sph_box_scene
}

TEST(SPHWeakForm, LambSpacingHalf)
{
  // The Lamb scene with the weak form, spacing 0.5 = h, smooth C6 pulse
  // (T = 2), window to t = 6, the auto filter, raw output.
  const auto e = elastosph_test::lamb_errors(
    "subsection SPH\n set Scheme = weak form\n set Particle spacing = 0.5\n"
    " set Smoothing length = 0.5\nend\n"
    "subsection Surface load\n set Time function = c6 bump\nend\n"
    "subsection Time\n set End time = 6\nend\n",
    false);
  std::cout << "[measured] weak form, spacing 0.5, c6 bump, auto filter: "
            << "rel. L2 of v_z centre " << e.first << ", (2,0,0) " << e.second
            << "\n";
  // Measured 0.930 / 1.005 with the cubic resampling of the traces (0.795
  // / 0.998 linearly: at 23 steps the samples are 0.35 apart; the
  // consistent scheme: 0.83 / 0.82; both resolve the pulse poorly at 0.5);
  // 5 % margin.
  EXPECT_LT(e.first, 0.98);
  EXPECT_LT(e.second, 1.05);
  // A zero trace would also score about 1: the scheme must converge. At
  // spacing 0.25 the errors fall (measured 0.504 / 0.747: 1.84x at the
  // centre, 1.35x at the surface point, where its first-order face rows
  // and the pulse's under-resolution weigh most).
  const auto fine = elastosph_test::lamb_errors(
    "subsection SPH\n set Scheme = weak form\n set Particle spacing = 0.25\n"
    " set Smoothing length = 0.25\nend\n"
    "subsection Surface load\n set Time function = c6 bump\nend\n"
    "subsection Time\n set End time = 6\nend\n",
    false);
  std::cout << "[measured] weak form, spacing 0.25: centre " << fine.first
            << ", (2,0,0) " << fine.second << "\n";
  EXPECT_LT(fine.first, e.first / 1.5);
  EXPECT_LT(fine.second, e.second / 1.2);
}
