// The paper's very-weak-form operator: patch tests, symmetry (Newton's third
// law), spectrum of a small free box, the discrete surface load.
#include <elastosph/boundary/surface_load.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/very_weak_operator.h>

#include "sph_test_tools.h"
#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>

using namespace elastosph;

namespace
{
  using elastosph_test::OperatorSetup;

  // The lattice sum sum_b K(x_a - x_b) V_b of the cubic spline at h = s,
  // computed directly from the kernel's radial profile: the force density
  // a rigid translation (1, 0, 0) feels at an interior particle.
  double
  lattice_self_force_xx(const double lambda, const double mu)
  {
    const Kernel<3> kernel(KernelType::cubic_spline, 1.0);
    double          sum = 0, shepard = 0;
    for (int i = -2; i <= 2; ++i)
      for (int j = -2; j <= 2; ++j)
        for (int k = -2; k <= 2; ++k)
          {
            const dealii::Tensor<1, 3> r({double(i), double(j), double(k)});
            const auto                 H = kernel.hessian(r);
            sum += mu * trace(H) + (lambda + mu) * H[0][0];
            shepard += kernel.value(r.norm());
          }
    // Every neighbour has the Shepard volume 1 / sum_b W_ab.
    return sum / shepard;
  }

  // The cubic spline's lattice sum over the layer k = 0 of the face (the
  // plane through the particle) and over the whole support, h = s = 1.
  std::pair<double, double>
  layer_and_full_kernel_sums()
  {
    const Kernel<3> kernel(KernelType::cubic_spline, 1.0);
    double          layer = 0, full = 0;
    for (int i = -2; i <= 2; ++i)
      for (int j = -2; j <= 2; ++j)
        for (int k = -2; k <= 2; ++k)
          {
            const double w = kernel.value(std::sqrt(i * i + j * j + k * k));
            full += w;
            layer += k == 0 ? w : 0.0;
          }
    return {layer, full};
  }
} // namespace

TEST(SPHOperator, InteriorPatchTests)
{
  // Free 10^3-cell box, spacing 1 = h, lambda = mu = 1.
  const OperatorSetup<3> s(elastosph_test::free_box(3, 10));
  const auto             inner = s.interior(2.0);
  ASSERT_GT(inner.size(), 100u);

  // Constant displacement: the lattice sum of kernel Hessians does not
  // vanish at h = spacing, so a rigid translation feels a force. It equals
  // the independently computed lattice sum at every interior particle.
  const double expected = lattice_self_force_xx(1.0, 1.0);
  const auto   L1 = s.apply([](const auto &, unsigned d) { return d == 0; });
  double       max_dev = 0;
  for (const auto a : inner)
    {
      max_dev = std::max(max_dev, std::abs(L1[a * 3] - expected));
      EXPECT_NEAR(L1[a * 3 + 1], 0.0, 1e-12);
    }
  EXPECT_LT(max_dev, 1e-11);
  std::cout << "[measured] rigid-translation force density at h = s: "
            << expected << " (nonzero: the paper's scheme is inconsistent)\n";
  EXPECT_GT(std::abs(expected), 0.01);

  // Linear displacement u = (y, 0, 0) + translation-free part: the force is
  // the constant-mode force times u(x_a) only (odd Hessian moments vanish).
  const auto L2 = s.apply(
    [](const auto &x, unsigned d) { return d == 0 ? x[1] - 5.0 : 0.0; });
  for (const auto a : inner)
    EXPECT_NEAR(L2[a * 3],
                expected * (s.disc->particles().position[a][1] - 5.0),
                1e-10);

  // Quadratic u_x = x^2 / 2: div sigma = (lambda + 2 mu) e_x = 3 e_x plus the
  // spurious term expected * u(x_a). Measured at the box centre.
  const auto   L3     = s.apply([](const auto &x, unsigned d) {
    return d == 0 ? 0.5 * (x[0] - 5.0) * (x[0] - 5.0) : 0.0;
  });
  unsigned int centre = 0;
  for (const auto a : inner)
    if (s.disc->particles().position[a].distance(dealii::Point<3>(5, 5, 5)) <
        1e-12)
      centre = a;
  // Independent value: the lattice sum of K_xx V (r_x^2 / 2).
  const Kernel<3> kernel(KernelType::cubic_spline, 1.0);
  double          lattice = 0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k)
        {
          const dealii::Tensor<1, 3> r({double(i), double(j), double(k)});
          const auto                 H = kernel.hessian(r);
          lattice +=
            s.disc->volume()[centre] * (trace(H) + 2 * H[0][0]) * 0.5 * i * i;
        }
  EXPECT_NEAR(L3[centre * 3], lattice, 1e-10);
  std::cout << "[measured] quadratic patch: (L u)_x at the centre "
            << L3[centre * 3] << ", exact div sigma 3 (error "
            << (L3[centre * 3] - 3) / 3 * 100 << " %)\n";
  // The paper's scheme overestimates div sigma by about 7 % at h = s.
  EXPECT_NEAR(L3[centre * 3], 3.0, 0.25);
}

TEST(SPHOperator, InteriorBlocksAreSymmetric)
{
  // Newton's third law for the interior operator: V_a K_ab V_b = V_b K_ba
  // V_a and each block is symmetric, so pair forces are equal and opposite.
  const OperatorSetup<3> s(elastosph_test::free_box(3, 8));
  const auto            &M     = s.op->block_matrix();
  const auto            &V     = s.disc->volume();
  double                 worst = 0;
  for (const auto a : s.interior(2.0))
    for (unsigned int k = M.row_start[a]; k < M.row_start[a + 1]; ++k)
      {
        const unsigned int b  = M.col[k];
        const long         kt = M.find(b, a);
        ASSERT_GE(kt, 0);
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            worst = std::max(worst,
                             std::abs(V[a] * M.block(k)[i * 3 + j] -
                                      V[b] * M.block(kt)[j * 3 + i]));
      }
  EXPECT_LT(worst, 1e-13);
}

TEST(SPHOperator, SmallFreeBoxSpectrum)
{
  // 5^3 particles, the paper's corrections. Eigenvalues of the operator
  // (dense, Eigen) and of its V-symmetric part.
  const OperatorSetup<3> s(elastosph_test::free_box(3, 4));
  const unsigned int     n = s.disc->n_particles() * 3;
  Eigen::MatrixXd        A = Eigen::MatrixXd::Zero(n, n);
  const auto            &M = s.op->block_matrix();
  for (unsigned int a = 0; a < s.disc->n_particles(); ++a)
    for (unsigned int k = M.row_start[a]; k < M.row_start[a + 1]; ++k)
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          A(a * 3 + i, M.col[k] * 3 + j) = M.block(k)[i * 3 + j];
  Eigen::VectorXd V(n);
  for (unsigned int a = 0; a < n; ++a)
    V(a) = s.disc->volume()[a / 3];
  // Symmetric part of V A (the energy form): positive eigenvalues are
  // directions in which the "strain energy" -u.VAu/2 is negative.
  const Eigen::MatrixXd VA = V.asDiagonal() * A;
  const Eigen::MatrixXd S  = 0.5 * (VA + VA.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> sym(S);
  const double scale      = sym.eigenvalues().cwiseAbs().maxCoeff();
  unsigned int n_positive = 0, n_zero = 0;
  for (int i = 0; i < sym.eigenvalues().size(); ++i)
    {
      n_positive += sym.eigenvalues()(i) > 1e-10 * scale;
      n_zero += std::abs(sym.eigenvalues()(i)) <= 1e-10 * scale;
    }
  // Full non-symmetric spectrum: growing modes of u'' = A u are
  // eigenvalues with positive real part or an imaginary part.
  Eigen::EigenSolver<Eigen::MatrixXd> full(A, false);
  unsigned int                        n_complex = 0, n_rigid = 0;
  double                              max_real = -1e300, growth = 0;
  for (int i = 0; i < full.eigenvalues().size(); ++i)
    {
      const auto e = full.eigenvalues()(i);
      n_complex += std::abs(e.imag()) > 1e-8 * scale;
      n_rigid += std::abs(e) < 1e-6 * scale;
      max_real = std::max(max_real, e.real());
      // u = exp(i w t) with w^2 = -e: growth rate |Im w|.
      growth = std::max(growth, std::abs(std::sqrt(-e).imag()));
    }
  std::cout << "[measured] 5^3 free box, paper's operator: " << n_positive
            << " positive and " << n_zero
            << " zero eigenvalues of the V-symmetric part, " << n_complex
            << " complex eigenvalues, largest real part " << max_real
            << ", near-zero eigenvalues (rigid modes) " << n_rigid
            << ", largest growth rate " << growth << " per unit time\n";
  // Pinned from the measurement: the V-symmetric part of the paper's
  // operator is negative definite, but the boundary terms make the operator
  // non-symmetric: complex eigenvalues, i.e. growing modes, and no exact
  // rigid-body modes
  // (a translation feels a force, see InteriorPatchTests). The stability
  // issue analyses the cause; this test fails if that changes.
  EXPECT_EQ(n_positive, 0u);
  EXPECT_GT(n_complex, 0u);
  EXPECT_GT(growth, 0.01);
  EXPECT_EQ(n_rigid, 0u);
}

// A Traction expression on the top face (7 x 7, no surface load) gives the
// total force area x T(t) on the patches, with its sign and in every
// component, for each scheme's face areas (the geometric, exact ones); the
// nodal quadrature of the summation-by-parts and weak-form schemes hands
// exactly that to the particles' momentum, sum_a V_a F_a.
TEST(SPHOperator, TractionExpressionTotalForce)
{
  for (const char *scheme :
       {"paper", "consistent", "summation by parts", "weak form"})
    {
      const std::string extra =
        std::string(scheme) == "paper" ? " set Area rule = geometric\n" : "";
      const Scene s = elastosph_test::paper_scene(
        std::string("subsection SPH\n set Scheme = ") + scheme + "\n" + extra +
        "end\nsubsection Surface load\n set Boundary id = -1\nend\n"
        "subsection Traction\n set Boundary ids = 5\n"
        " set Expression = 0.5; -0.25 * t; -2 * t * t\nend\n");
      const elastosph_test::DiscretizationSetup<3> set_up(s);
      const auto                                  &disc = set_up.disc;
      const SurfaceLoad<3>                         load(s, disc);
      const double                                 t     = 1.5;
      const std::array<double, 3>                  exact = {
                         {49 * 0.5, -49 * 0.25 * t, -49 * 2 * t * t}};
      const auto patch    = load.total_patch_force(t);
      const auto momentum = load.total_particle_force(t);
      std::cout << "[measured] " << scheme << ": sum A_p T_p = " << patch
                << ", sum V_a F_a = " << momentum << "\n";
      const bool nodal = std::string(scheme) == "summation by parts" ||
                         std::string(scheme) == "weak form";
      for (unsigned int d = 0; d < 3; ++d)
        {
          EXPECT_NEAR(patch[d], exact[d], 1e-11) << scheme << " " << d;
          if (nodal)
            EXPECT_NEAR(momentum[d], exact[d], 1e-11) << scheme << " " << d;
        }
    }
}

// On a Gmsh mesh a boundary id that folds (l_shape.msh's id 3 turns by 90
// degrees at the re-entrant corner, length 2) gets one patch per direction
// at the fold: a unit normal traction there integrates to the id's length
// (one merged patch had 1/sqrt(2) of the two faces' area: -1.927 at
// spacing 0.25, -1.963 at 0.125).
TEST(SPHOperator, TractionOnAFoldedMeshFace)
{
  for (const char *spacing : {"0.25", "0.125"})
    {
      const Scene s = read_scene_from_string(
        "set Dimension = 2\n"
        "subsection Geometry\n set Shape = gmsh\n set Mesh file = " +
          std::string(ELASTOSPH_SOURCE_DIR) +
          "/tests/data/l_shape.msh\nend\n"
          "subsection SPH\n set Scheme = weak form\n set Particle spacing = " +
          spacing +
          "\nend\nsubsection Boundary conditions\n set Fixed = 1\n"
          " set Fixed displacement = 0; 0\nend\n"
          "subsection Surface load\n set Boundary id = -1\nend\n"
          "subsection Traction\n set Boundary ids = 3\n"
          " set Expression = 0; -1\nend\n"
          "subsection Receivers\n set Points =\nend\n",
        "fold.prm");
      const elastosph_test::DiscretizationSetup<2> set_up(s);
      const auto                                  &disc = set_up.disc;
      const SurfaceLoad<2>                         load(s, disc);
      const auto total = load.total_patch_force(0.0);
      std::cout << "[measured] spacing " << spacing
                << ": traction total on id 3 = " << total << "\n";
      EXPECT_NEAR(total[0], 0.0, 1e-12);
      EXPECT_NEAR(total[1], -2.0, 1e-9);
    }
}

TEST(SPHOperator, SurfaceLoadTotalForce)
{
  // The discrete traction integrates to amplitude x square area exactly
  // with geometric areas, also when the square's edges fall between
  // particles (spacing 7/9, 7/11, 7/15: edges at 0.5 lie mid-way or off the
  // lattice); with Shepard areas (eq. 20) each face particle's area is
  // s^2 / (S sum_0) with S = 10 h / 7 (eq. 40) and sum_0 the kernel's
  // lattice sum over the face layer, so the total is 7 / (10 sum_0).
  // The momentum the particles receive, sum V_a F_a, follows from the same
  // lattice sums (virtual layers complete the Shepard volumes, the kernel
  // correction counts real neighbours only): the particle quadrature
  // (eq. 19) loads the face rows with the share sum_0 / sum_full of the
  // support, the neighbour quadrature spreads half of each patch over the
  // second layer too, 1/2 (1 + sum_0 / sum_full). Independent of the
  // spacing; the consistent scheme must reach 1.
  const auto [sum_0, sum_full] = layer_and_full_kernel_sums();
  const double shepard_total   = 7.0 / (10.0 * sum_0);
  for (const char *spacing :
       {"0.5", "0.7", "0.7777777777777778", "0.6363636363636364"})
    for (const char *rule : {"geometric", "shepard"})
      for (const char *quadrature : {"particle", "neighbour"})
        {
          const Scene s = elastosph_test::paper_scene(
            std::string("subsection SPH\n set Particle spacing = ") + spacing +
            "\n set Smoothing length = " + spacing + "\n set Area rule = " +
            rule + "\n set Traction quadrature = " + quadrature + "\nend\n");
          const elastosph_test::DiscretizationSetup<3> set_up(s);
          const auto                                  &disc = set_up.disc;
          const SurfaceLoad<3>                         load(s, disc);
          // At t = 1 the triangle pulse is 1: force (0, 0, -1 * 1.0^2).
          const auto patch    = load.total_patch_force(1.0);
          const auto momentum = load.total_particle_force(1.0);
          std::cout << "[measured] spacing " << spacing << ", " << rule
                    << " areas, " << quadrature
                    << " quadrature: sum A_p T_p = " << patch[2]
                    << ", sum V_a F_a = " << momentum[2] << "\n";
          EXPECT_NEAR(patch[0], 0.0, 1e-14);
          const double total =
            std::string(rule) == "geometric" ? 1.0 : shepard_total;
          const double share = std::string(quadrature) == "particle"
                                 ? sum_0 / sum_full
                                 : 0.5 * (1 + sum_0 / sum_full);
          EXPECT_NEAR(patch[2], -total, 1e-12);
          EXPECT_NEAR(momentum[2], -share * total, 1e-9);
        }
  // The numbers: sum_0 = 0.70060, sum_full = 0.99997 (a plane integral of
  // 1 / S = 0.7 and a volume integral of 1).
  EXPECT_NEAR(sum_0, 0.7, 1e-3);
  EXPECT_NEAR(sum_full, 1.0, 1e-4);
}

TEST(SPHOperator, ConsistentSchemeQuadraticPatchTestEverywhere)
{
  // Every row, boundary rows included, is exact for quadratic fields:
  // (L u)_a + sum_p W_ab A_p sigma(u)(x_b) n_p = div sigma(u), i.e. a
  // quadratic field loaded by its own body force and traction stays at rest.
  // On the lattice, with jittered particles (the scheme exists for them),
  // with lambda != mu, with each kernel, and on a Gmsh mesh
  // (tests/data/small_box.msh, 2 x 1 x 1, every face free).
  std::vector<std::pair<unsigned int, Scene>> cases;
  for (const unsigned int dim : {2u, 3u})
    for (const double jitter : {0.0, 0.3})
      {
        Scene scene =
          elastosph_test::free_box(dim, 6, " set Scheme = consistent\n", 0.5);
        scene.geometry.jitter = jitter;
        if (jitter > 0)
          {
            scene.material.lame_lambda = 1.9;
            scene.material.lame_mu     = 0.7;
          }
        cases.emplace_back(dim, scene);
      }
  // The other kernels (3D lattice, h = spacing).
  for (const std::string kernel :
       {"quintic spline", "wendland c2", "wendland c4"})
    cases.emplace_back(3,
                       elastosph_test::free_box(3,
                                                6,
                                                " set Scheme = consistent\n"
                                                " set Kernel = " +
                                                  kernel + "\n",
                                                0.5));
  cases.emplace_back(
    3,
    read_scene_from_string(
      "set Dimension = 3\nsubsection Geometry\n set Shape = gmsh\n"
      " set Mesh file = " ELASTOSPH_TEST_DATA "/small_box.msh\nend\n"
      "subsection Boundary conditions\n set Free = 1, 2, 3, 4, 5, 6\n"
      " set Transmitting =\nend\n"
      "subsection Surface load\n set Boundary id = -1\nend\n"
      "subsection Receivers\n set Points =\nend\n"
      "subsection SPH\n set Scheme = consistent\n set Particle spacing = "
      "0.25\n set Smoothing length = 0.25\nend\n",
      "mesh.prm"));
  for (const auto &[dim, scene] : cases)
    {
      const double lambda = scene.material.lame_lambda,
                   mu     = scene.material.lame_mu;
      const auto run      = [&](auto dim_tag) {
        constexpr int                           d = decltype(dim_tag)::value;
        const OperatorSetup<d>                  s(scene);
        const elastosph_test::QuadraticField<d> field;
        const auto Lu   = s.apply([&](const dealii::Point<d> &x, unsigned i) {
          return field.value(x, i);
        });
        const auto grad = [&](const dealii::Point<d> &x) {
          return field.gradient(x);
        };
        const dealii::Tensor<1, d> div_sigma = field.div_sigma(lambda, mu);
        const auto                &disc      = *s.disc;
        const auto                &x         = disc.particles().position;
        double                     worst     = 0;
        for (unsigned int a = 0; a < disc.n_particles(); ++a)
          {
            dealii::Tensor<1, d> r;
            for (int i = 0; i < d; ++i)
              r[i] = Lu[a * d + i];
            // Add the traction quadrature of sigma(u) n over the support.
            const auto &nb = disc.neighbors();
            for (unsigned int k = nb.start[a]; k < nb.start[a + 1]; ++k)
              {
                const unsigned int b = nb.index[k];
                if (!disc.on_boundary(b))
                  continue;
                const auto   G = grad(x[b]);
                const double W = disc.kernel().value(x[a].distance(x[b]));
                for (unsigned int p = disc.particles().patch_start[b];
                     p < disc.particles().patch_start[b + 1];
                     ++p)
                  {
                    r += W * disc.patch_area()[p] *
                         elastosph_test::hooke_traction(G,
                                                        disc.patch_normal(p),
                                                        lambda,
                                                        mu);
                  }
              }
            worst = std::max(worst, (r - div_sigma).norm());
          }
        double off_lattice = 0;
        for (unsigned int a = 0; a < disc.n_particles(); ++a)
          for (int i = 0; i < d; ++i)
            off_lattice =
              std::max(off_lattice,
                       std::abs(x[a][i] / 0.5 - std::round(x[a][i] / 0.5)));
        if (scene.geometry.jitter > 0)
          EXPECT_GT(off_lattice, 0.1);
        std::cout << "[measured] consistent scheme, " << d << "D, "
                  << (scene.geometry.shape == Shape::gmsh
                             ? "Gmsh mesh"
                             : "jitter " + std::to_string(scene.geometry.jitter))
                  << ", " << to_string(scene.sph.kernel) << ", lambda "
                  << lambda << ", mu " << mu
                  << ": largest quadratic patch-test residual " << worst
                  << " (|div sigma| " << div_sigma.norm() << ")\n";
        EXPECT_LT(worst, 1e-10 * div_sigma.norm());
      };
      if (dim == 2)
        run(std::integral_constant<int, 2>());
      else
        run(std::integral_constant<int, 3>());
    }
}

TEST(SPHOperator, PointForceTotal)
{
  // Half width = 0 makes the load a point force of magnitude Amplitude: its
  // patch quadrature delivers exactly -A f(t) e_z in every scheme, at a
  // lattice point and between particles (x = 0.3). At t = 0.7 the triangle
  // pulse (T = 2) is 0.7.
  for (const char *scheme :
       {"paper", "consistent", "weak form", "summation by parts"})
    for (const char *center : {"0, 0, 0", "0.3, 0.1, 0"})
      {
        const Scene s = elastosph_test::paper_scene(
          std::string("subsection SPH\n set Scheme = ") + scheme +
          "\nend\nsubsection Surface load\n set Half width = 0\n"
          " set Amplitude = 2.5\n set Center = " +
          center + "\nend\nsubsection Receivers\n set Points = 1, 1, 0\nend\n");
        const elastosph_test::DiscretizationSetup<3> set_up(s);
        const auto                                  &disc = set_up.disc;
        const SurfaceLoad<3>                         load(s, disc);
        const auto patch = load.total_patch_force(0.7);
        std::cout << "[measured] point force, " << scheme << ", centre ("
                  << center << "): sum A_p T_p = (" << patch[0] << ", "
                  << patch[1] << ", " << patch[2] << ")\n";
        EXPECT_NEAR(patch[2], -2.5 * 0.7, 1e-12);
        EXPECT_NEAR(patch[0], 0.0, 1e-12);
        EXPECT_NEAR(patch[1], 0.0, 1e-12);
      }
}

// The square load's overlap rule on a Gmsh mesh: the patches are the
// vertices' (the mesh refined until no edge exceeds the Particle spacing),
// so they must measure with the vertices' spacing, not the requested one.
// On tests/data/small_box.msh (unit cells) a spacing of 0.3 gives vertices
// 0.25 apart, and the total force of the 0.7 x 0.7 square read -0.444
// (0.2: -0.517) against the exact -0.49.
TEST(SPHOperator, SquareLoadTotalOnAGmshMesh)
{
  for (const double s : {0.3, 0.25, 0.2, 0.14})
    {
      std::ostringstream text;
      text << "subsection Geometry\n set Shape = gmsh\n set Mesh file = "
           << ELASTOSPH_TEST_DATA << "/small_box.msh\nend\n"
           << "subsection SPH\n set Scheme = consistent\n"
           << " set Particle spacing = " << s
           << "\n set Smoothing length = " << s
           << "\nend\nsubsection Boundary conditions\n set Free = 2\n"
           << " set Transmitting =\nend\nsubsection Surface load\n"
           << " set Boundary id = 2\n set Center = 1, 0.5, 1\n"
           << " set Half width = 0.35\nend\n"
           << "subsection Receivers\n set Points = 1, 0.5, 1\nend\n";
      const Scene scene = read_scene_from_string(text.str(), "m.prm");
      const elastosph_test::DiscretizationSetup<3> set_up(scene);
      const auto                                  &disc = set_up.disc;
      const SurfaceLoad<3>                         load(scene, disc);
      // The triangle pulse (T = 2) is 1 at t = 1.
      const auto total = load.total_patch_force(1.0);
      std::cout << "[measured] Gmsh box, spacing " << s << " (vertices "
                << disc.particles().spacing << " apart): total force "
                << total[2] << "\n";
      // Round-off of the mesh's vertices: 1.2e-12 measured.
      EXPECT_NEAR(total[2], -0.49, 1e-10) << s;
    }
}

TEST(SPHOperator, PaperCorrectionsAgainstLatticeSums)
{
  // The paper's corrections, each switched off (the ablations of the
  // benchmark), at the face particle (0, 0, 0), 3.5 from every edge, spacing
  // = h = 0.5: the Shepard volume s^3 / sum_b W_ab over the lattice with
  // the virtual layers completing the support is s^3 / sum_full; the volume
  // correction (eq. 24-25) halves it (half the support inside); without
  // virtual layers the sum holds the face layer and the two below, (sum_0 +
  // sum_full) / 2. The traction quadrature's momentum share sum_0 /
  // sum_full (SurfaceLoadTotalForce) halves without the kernel correction
  // alpha = 1 / sum_b W_ab V_b, which is 2 at a face particle.
  const auto [sum_0, sum_full] = layer_and_full_kernel_sums();
  const double s3              = 0.125;
  struct Case
  {
    std::string name, lines;
    double      volume, share;
  };
  const std::vector<Case> cases = {
    {"all corrections", "", s3 / (2 * sum_full), sum_0 / sum_full},
    {"no volume correction",
     " set Volume correction = false\n",
     s3 / sum_full,
     -1},
    {"no volume correction, no virtual layers",
     " set Volume correction = false\n set Virtual layers = 0\n",
     s3 / (0.5 * (sum_0 + sum_full)),
     -1},
    {"no kernel correction",
     " set Kernel correction = false\n",
     s3 / (2 * sum_full),
     0.5 * sum_0 / sum_full}};
  for (const auto &c : cases)
    {
      const Scene s = elastosph_test::paper_scene(
        "subsection SPH\n set Area rule = geometric\n" + c.lines + "end\n");
      const elastosph_test::DiscretizationSetup<3> set_up(s);
      const auto                                  &disc = set_up.disc;
      const auto  &x = disc.particles().position;
      unsigned int a = 0;
      while (x[a].norm() > 1e-12)
        ++a;
      const SurfaceLoad<3> load(s, disc);
      const double         share =
        -load.total_particle_force(1.0)[2] / -load.total_patch_force(1.0)[2];
      std::cout << "[measured] paper's scheme, " << c.name
                << ": V(0, 0, 0) = " << disc.volume()[a] << " (lattice sums "
                << c.volume << "), momentum share " << share << "\n";
      EXPECT_NEAR(disc.volume()[a], c.volume, 1e-12 * c.volume);
      if (c.share > 0)
        EXPECT_NEAR(share, c.share, 1e-9);
    }
}

TEST(SPHOperator, PaperAreaCorrectionAtEdgesAndCorners)
{
  // The paper's Shepard area of a top-face particle is FA / sum_c S W_bc
  // (eq. 20, 27), FA the fraction of its support disc on the face: 1 inside
  // the face, 1/2 at an edge (the disc's centre on the edge), 1/4 at a
  // corner. Area correction = false leaves FA = 1.
  const auto top_areas = [](const bool corrected) {
    const Scene s = elastosph_test::paper_scene(
      std::string("subsection SPH\n set Area correction = ") +
      (corrected ? "true" : "false") + "\nend\n");
    const elastosph_test::DiscretizationSetup<3> set_up(s);
    const auto                                  &disc = set_up.disc;
    std::map<std::string, double>                area;
    const auto                                  &particles = disc.particles();
    for (unsigned int b = 0; b < disc.n_particles(); ++b)
      for (unsigned int p = particles.patch_start[b];
           p < particles.patch_start[b + 1];
           ++p)
        if (particles.patches[p].boundary_id == 5)
          {
            const auto &x = particles.position[b];
            if (x.distance(dealii::Point<3>(0, 0, 0)) < 1e-12)
              area["inside"] = disc.patch_area()[p];
            else if (x.distance(dealii::Point<3>(3.5, 0, 0)) < 1e-12)
              area["edge"] = disc.patch_area()[p];
            else if (x.distance(dealii::Point<3>(3.5, 3.5, 0)) < 1e-12)
              area["corner"] = disc.patch_area()[p];
          }
    EXPECT_EQ(area.size(), 3u);
    return area;
  };
  const auto with    = top_areas(true);
  const auto without = top_areas(false);
  for (const auto &[where, fraction] :
       std::map<std::string, double>{{"inside", 1.0},
                                     {"edge", 0.5},
                                     {"corner", 0.25}})
    {
      std::cout << "[measured] paper's area at the top face's " << where << ": "
                << with.at(where) << " corrected, " << without.at(where)
                << " not\n";
      EXPECT_NEAR(with.at(where) / without.at(where), fraction, 1e-6) << where;
    }
}
