// Scenes for the SPH tests: small boxes built from scene text, so the tests
// exercise the same parsing and set-up as the program.
#ifndef elastosph_tests_sph_test_tools_h
#define elastosph_tests_sph_test_tools_h

#include <elastosph/analysis/lamb_reference.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/block_sparse_matrix.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/sph_operator.h>
#include <elastosph/sph/sph_solver.h>

#include <Eigen/Dense>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace elastosph_test
{
  /**
   * The fixed quadratic field of the patch tests, u_i = 0.1 i + 0.2 x_0 -
   * 0.3 x_{dim-1} + sum_jk c_ijk x_j x_k / 2 (c symmetric in j, k), its
   * gradient and the constant div sigma(u).
   */
  template <int dim>
  struct QuadraticField
  {
    static constexpr double c[3][3][3] = {
      {{0.3, -0.2, 0.1}, {-0.2, 0.5, 0.0}, {0.1, 0.0, -0.4}},
      {{0.2, 0.1, -0.3}, {0.1, -0.6, 0.2}, {-0.3, 0.2, 0.1}},
      {{-0.1, 0.4, 0.2}, {0.4, 0.3, -0.1}, {0.2, -0.1, 0.6}}};

    double
    value(const dealii::Point<dim> &x, const unsigned int i) const
    {
      double v = 0.1 * i + 0.2 * x[0] - 0.3 * x[dim - 1];
      for (int j = 0; j < dim; ++j)
        for (int k = 0; k < dim; ++k)
          v += 0.5 * c[i][j][k] * x[j] * x[k];
      return v;
    }

    dealii::Tensor<2, dim>
    gradient(const dealii::Point<dim> &x) const
    {
      dealii::Tensor<2, dim> G;
      for (int i = 0; i < dim; ++i)
        {
          G[i][0] += 0.2;
          G[i][dim - 1] -= 0.3;
          for (int j = 0; j < dim; ++j)
            for (int k = 0; k < dim; ++k)
              G[i][j] += c[i][j][k] * x[k];
        }
      return G;
    }

    dealii::Tensor<1, dim>
    div_sigma(const double lambda, const double mu) const
    {
      dealii::Tensor<1, dim> d;
      for (int i = 0; i < dim; ++i)
        for (int j = 0; j < dim; ++j)
          d[i] += (lambda + mu) * c[j][j][i] + mu * c[i][j][j];
      return d;
    }
  };

  /// Hooke's traction sigma(G) n of the displacement gradient G.
  template <int dim>
  dealii::Tensor<1, dim>
  hooke_traction(const dealii::Tensor<2, dim> &G,
                 const dealii::Tensor<1, dim> &n,
                 const double                  lambda,
                 const double                  mu)
  {
    dealii::Tensor<1, dim> t;
    for (int i = 0; i < dim; ++i)
      {
        t[i] = lambda * trace(G) * n[i];
        for (int j = 0; j < dim; ++j)
          t[i] += mu * (G[i][j] + G[j][i]) * n[j];
      }
    return t;
  }

  /// The default scene file with the paper's scheme, plus @p overrides.
  inline elastosph::Scene
  paper_scene(const std::string &overrides = "")
  {
    std::ifstream in(std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d.prm");
    std::ostringstream text;
    // The paper's scheme unless the overrides choose another.
    text << in.rdbuf() << "\nsubsection SPH\n set Scheme = paper\nend\n"
         << overrides;
    return elastosph::read_scene_from_string(text.str(), "lamb_3d.prm");
  }

  /**
   * Run the SPH solver on @p scene and return the relative L2 error of the
   * vertical velocity (raw or sharpened output) at each receiver against
   * the exact Lamb solution, sampled at @p n_samples + 1 even times over
   * [0, End time].
   */
  template <int dim>
  std::vector<double>
  lamb_vertical_velocity_errors(const elastosph::Scene &scene,
                                const bool              sharpened,
                                const unsigned int      n_samples)
  {
    using namespace elastosph;
    const Domain<dim>  domain(scene);
    SPHSolver<dim>     solver(scene, domain);
    std::ostringstream log;
    solver.run(log);
    std::vector<double> times;
    for (unsigned int k = 0; k <= n_samples; ++k)
      times.push_back(k * scene.time.end_time / n_samples);
    const auto          ref = lamb_reference<dim>(scene, times);
    std::vector<double> errors;
    for (const auto &row :
         compare_traces(scene, ref, solver.traces(sharpened), "sph"))
      if (row.component == (dim == 3 ? "vz" : "vy"))
        errors.push_back(row.rel_l2);
    return errors;
  }

  /**
   * Run the SPH solver on paper_scene(@p overrides) and return the relative
   * L2 error of v_z (raw or sharpened output) at each receiver against the
   * exact solution.
   */
  inline std::vector<double>
  lamb_vz_errors(const std::string &overrides, const bool sharpened)
  {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("elastosph_lamb_" + std::to_string(::getpid()));
    const auto vz = lamb_vertical_velocity_errors<3>(
      paper_scene(overrides + "\nsubsection Output\n set Directory = " +
                  dir.string() + "\n set Plot = false\nend\n"),
      sharpened,
      400);
    std::filesystem::remove_all(dir);
    return vz;
  }

  /// lamb_vz_errors at the load centre and at (2, 0, 0), the scene's two
  /// receivers.
  inline std::pair<double, double>
  lamb_errors(const std::string &overrides, const bool sharpened)
  {
    const auto vz = lamb_vz_errors(overrides, sharpened);
    return {vz.at(0), vz.at(1)};
  }

  /// A free box [0, n s]^dim (all faces free, no load, no receivers), the
  /// paper's scheme unless @p sph_lines sets one.
  inline elastosph::Scene
  free_box(const unsigned int dim,
           const unsigned int cells,
           const std::string &sph_lines = "",
           const double       spacing   = 1.0)
  {
    const std::string  L = std::to_string(cells * spacing);
    std::ostringstream text;
    text << "set Dimension = " << dim << "\n"
         << "subsection Geometry\n set Lower corner = "
         << (dim == 2 ? "0, 0" : "0, 0, 0") << "\n set Upper corner = "
         << (dim == 2 ? L + ", " + L : L + ", " + L + ", " + L) << "\nend\n"
         << "subsection Surface load\n set Boundary id = -1\n set Center = "
         << (dim == 2 ? "0, 0" : "0, 0, 0") << "\nend\n"
         << "subsection Receivers\n set Points =\nend\n"
         << "subsection SPH\n"
         << (sph_lines.find("Scheme") == std::string::npos
               ? " set Scheme = paper\n"
               : "")
         << " set Particle spacing = " << spacing << "\n"
         << " set Smoothing length = " << spacing << "\n"
         << sph_lines << "\nend\n";
    return elastosph::read_scene_from_string(text.str(), "free_box.prm");
  }

  /// The domain and the SPH discretisation (particles, volumes, areas) of
  /// a scene, as a run builds them.
  template <int dim>
  struct DiscretizationSetup
  {
    elastosph::Domain<dim>            domain;
    elastosph::SPHDiscretization<dim> disc;

    explicit DiscretizationSetup(const elastosph::Scene &scene)
      : domain(scene)
      , disc(scene, domain, elastosph::generate_particles(scene, domain))
    {}
  };

  /**
   * A scene's discretisation and the operator of its scheme, built as the
   * solver builds them; interior() and apply() for patch tests.
   */
  template <int dim>
  struct OperatorSetup
  {
    elastosph::Scene                                   scene;
    std::unique_ptr<elastosph::Domain<dim>>            domain;
    std::unique_ptr<elastosph::SPHDiscretization<dim>> disc;
    std::unique_ptr<elastosph::SPHOperator<dim>>       op;

    explicit OperatorSetup(const elastosph::Scene &s)
      : scene(s)
      , domain(std::make_unique<elastosph::Domain<dim>>(scene))
      , disc(std::make_unique<elastosph::SPHDiscretization<dim>>(
          scene,
          *domain,
          elastosph::generate_particles(scene, *domain)))
      , op(elastosph::create_sph_operator(*disc, scene.material))
    {}

    // Particles at least @p margin from every face of the box.
    std::vector<unsigned int>
    interior(const double margin) const
    {
      std::vector<unsigned int> list;
      for (unsigned int a = 0; a < disc->n_particles(); ++a)
        {
          bool ok = true;
          for (unsigned int d = 0; d < dim; ++d)
            ok = ok &&
                 disc->particles().position[a][d] >=
                   domain->lower()[d] + margin - 1e-12 &&
                 disc->particles().position[a][d] <=
                   domain->upper()[d] - margin + 1e-12;
          if (ok)
            list.push_back(a);
        }
      return list;
    }

    std::vector<double>
    apply(const std::function<double(const dealii::Point<dim> &, unsigned)> &f)
      const
    {
      std::vector<double> u(disc->n_particles() * dim), Lu(u.size());
      for (unsigned int a = 0; a < disc->n_particles(); ++a)
        for (unsigned int d = 0; d < dim; ++d)
          u[a * dim + d] = f(disc->particles().position[a], d);
      op->vmult(Lu, u);
      return Lu;
    }
  };

  /**
   * -V^{1/2} M V^{-1/2} / rho as a dense matrix (dim unknowns per
   * particle): symmetric exactly when M is symmetric in the volumes V, with
   * the spectrum of -M / rho.
   */
  template <int dim>
  Eigen::MatrixXd
  volume_scaled_dense(const elastosph::BlockSparseMatrix<dim> &M,
                      const std::vector<double>               &V,
                      const double                             rho)
  {
    const unsigned int n = M.n_rows() * dim;
    Eigen::MatrixXd    A = Eigen::MatrixXd::Zero(n, n);
    for (unsigned int a = 0; a < M.n_rows(); ++a)
      for (unsigned int k = M.row_start[a]; k < M.row_start[a + 1]; ++k)
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            A(dim * a + i, dim * M.col[k] + j) =
              -M.block(k)[i * dim + j] * std::sqrt(V[a] / V[M.col[k]]) / rho;
    return A;
  }
} // namespace elastosph_test

#endif
