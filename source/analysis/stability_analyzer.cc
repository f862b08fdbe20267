// The dispersion and stability analyser (issue 6): lattice symbols of the
// SPH interior row and of the lumped FEM Q1/Q2 stencils, spectra of small
// boxes, and short runs of the real time stepping.
#include <elastosph/analysis/stability_analyzer.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/base/text.h>
#include <elastosph/boundary/dashpots.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/kernel.h>
#include <elastosph/sph/sbp_derivative.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/sph_operator.h>
#include <elastosph/sph/sph_solver.h>

#include <deal.II/base/exceptions.h>
#include <deal.II/lac/lapack_full_matrix.h>

// GCC 12 reports -Wmaybe-uninitialized inside its own AVX-512 intrinsics
// (the _mm512_undefined_pd() placeholders) when it inlines Eigen's complex
// packet code; a false positive of the compiler, silenced for this file.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <ostream>
#include <random>
#include <sstream>

namespace elastosph
{
  namespace
  {
    using Complex = std::complex<double>;

    template <int dim>
    Eigen::MatrixXcd
    scaled_symbol(const LatticeSymbol<dim>      &symbol,
                  const std::array<double, dim> &k)
    {
      const unsigned int n = symbol.n_types() * dim;
      Eigen::MatrixXcd   S = Eigen::MatrixXcd::Zero(n, n);
      for (const auto &e : symbol.entries)
        {
          double phase = 0;
          for (unsigned int d = 0; d < dim; ++d)
            phase += k[d] * e.offset[d];
          const Complex f(std::cos(phase), std::sin(phase));
          for (unsigned int i = 0; i < dim; ++i)
            for (unsigned int j = 0; j < dim; ++j)
              S(e.row_type * dim + i, e.col_type * dim + j) +=
                e.block[i * dim + j] * f;
        }
      // -M^-1/2 S M^-1/2: its eigenvalues are omega^2.
      for (unsigned int r = 0; r < n; ++r)
        for (unsigned int c = 0; c < n; ++c)
          S(r, c) *=
            -1.0 / std::sqrt(symbol.mass[r / dim] * symbol.mass[c / dim]);
      return S;
    }

    /// Eigenvalues (ascending real part) and, on request, eigenvectors.
    template <int dim>
    void
    eigen_decomposition(const LatticeSymbol<dim>      &symbol,
                        const std::array<double, dim> &k,
                        std::vector<Complex>          &values,
                        Eigen::MatrixXcd              *vectors)
    {
      const Eigen::MatrixXcd A     = scaled_symbol<dim>(symbol, k);
      const double           scale = std::max(A.norm(), 1e-300);
      const unsigned int     n     = A.rows();
      values.resize(n);
      if ((A - A.adjoint()).norm() < 1e-12 * scale)
        {
          const Eigen::MatrixXcd H = 0.5 * (A + A.adjoint());
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(
            H,
            vectors ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
          for (unsigned int i = 0; i < n; ++i)
            values[i] = es.eigenvalues()(i);
          if (vectors)
            *vectors = es.eigenvectors();
          return;
        }
      Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(A, vectors != nullptr);
      std::vector<unsigned int>                   order(n);
      for (unsigned int i = 0; i < n; ++i)
        order[i] = i;
      std::sort(order.begin(), order.end(), [&](unsigned a, unsigned b) {
        return es.eigenvalues()(a).real() < es.eigenvalues()(b).real();
      });
      for (unsigned int i = 0; i < n; ++i)
        values[i] = es.eigenvalues()(order[i]);
      if (vectors)
        {
          vectors->resize(n, n);
          for (unsigned int i = 0; i < n; ++i)
            vectors->col(i) = es.eigenvectors().col(order[i]);
        }
    }

    /// Growth rate |Im omega| of a mode with omega^2 = @p lambda.
    double
    growth_rate(const Complex lambda)
    {
      return std::abs(std::sqrt(lambda).imag());
    }

    template <int dim>
    std::vector<std::pair<std::string, std::array<double, dim>>>
    lattice_directions()
    {
      std::vector<std::pair<std::string, std::array<double, dim>>> list;
      if constexpr (dim == 2)
        {
          list.push_back({"10", {{1.0, 0.0}}});
          list.push_back({"11", {{std::sqrt(0.5), std::sqrt(0.5)}}});
        }
      else
        {
          const double a = std::sqrt(0.5), b = 1 / std::sqrt(3.0);
          list.push_back({"100", {{1.0, 0.0, 0.0}}});
          list.push_back({"110", {{a, a, 0.0}}});
          list.push_back({"111", {{b, b, b}}});
        }
      return list;
    }

    /// Lattice key of an offset (integer multiples of the spacing).
    template <int dim>
    std::array<long, dim>
    lattice_key(const std::array<double, dim> &r, const double s)
    {
      std::array<long, dim> key;
      for (unsigned int d = 0; d < dim; ++d)
        key[d] = std::lround(r[d] / s);
      return key;
    }

    constexpr unsigned int numbers_invalid = static_cast<unsigned int>(-1);

    template <int dim>
    unsigned int
    find_particle(const ParticleSet<dim>   &ps,
                  const dealii::Point<dim> &x,
                  const double              tolerance)
    {
      for (unsigned int a = 0; a < ps.n_real(); ++a)
        if (ps.position[a].distance(x) < tolerance)
          return a;
      return numbers_invalid;
    }

    std::string
    csv_number(const double x)
    {
      std::ostringstream s;
      s << std::setprecision(10) << x;
      return s.str();
    }
  } // namespace

  // ---------------------------------------------------------------------
  // LatticeSymbol

  template <int dim>
  std::vector<double>
  LatticeSymbol<dim>::frequencies_squared(const std::array<double, dim> &k,
                                          double *max_imag) const
  {
    std::vector<Complex> values;
    eigen_decomposition<dim>(*this, k, values, nullptr);
    std::vector<double> result(values.size());
    double              imag = 0;
    for (unsigned int i = 0; i < values.size(); ++i)
      {
        result[i] = values[i].real();
        imag      = std::max(imag, std::abs(values[i].imag()));
      }
    if (max_imag)
      *max_imag = imag;
    return result;
  }

  template <int dim>
  std::vector<double>
  LatticeSymbol<dim>::acoustic_branches(const std::array<double, dim> &k) const
  {
    std::vector<Complex> values;
    Eigen::MatrixXcd     vectors;
    eigen_decomposition<dim>(*this, k, values, &vectors);
    const unsigned int nt         = n_types();
    double             total_mass = 0;
    for (const double m : mass)
      total_mass += m;
    double knorm = 0;
    for (unsigned int d = 0; d < dim; ++d)
      knorm += k[d] * k[d];
    knorm = std::sqrt(knorm);

    // Weight of each eigenvector on the node-uniform amplitudes
    // (sqrt(M_t) e_d in the scaled variables) and its polarisation there.
    struct Branch
    {
      double lambda, weight, longitudinal;
    };
    std::vector<Branch> branches;
    for (unsigned int i = 0; i < values.size(); ++i)
      {
        std::array<Complex, dim> p{};
        for (unsigned int t = 0; t < nt; ++t)
          for (unsigned int d = 0; d < dim; ++d)
            p[d] += std::sqrt(mass[t] / total_mass) * vectors(t * dim + d, i);
        double  weight = 0;
        Complex along  = 0;
        for (unsigned int d = 0; d < dim; ++d)
          {
            weight += std::norm(p[d]);
            along += p[d] * (knorm > 0 ? k[d] / knorm : (d == 0 ? 1.0 : 0.0));
          }
        branches.push_back({values[i].real(),
                            weight,
                            weight > 0 ? std::norm(along) / weight : 0});
      }
    std::sort(branches.begin(),
              branches.end(),
              [](const auto &a, const auto &b) { return a.weight > b.weight; });
    branches.resize(dim);
    // P first, then the shear branches ascending.
    std::sort(branches.begin(),
              branches.end(),
              [](const auto &a, const auto &b) {
                return a.longitudinal > b.longitudinal;
              });
    std::sort(branches.begin() + 1,
              branches.end(),
              [](const auto &a, const auto &b) { return a.lambda < b.lambda; });
    std::vector<double> result;
    for (const auto &b : branches)
      result.push_back(b.lambda);
    return result;
  }

  // ---------------------------------------------------------------------
  // Symbols

  template <int dim>
  LatticeSymbol<dim>
  sph_lattice_symbol(const Scene &scene)
  {
    AssertThrow(scene.dimension == dim, dealii::ExcInternalError());
    const double       s = scene.sph.particle_spacing;
    const Kernel<dim>  kernel(scene.sph.kernel, scene.sph.h());
    const unsigned int reach = std::ceil(kernel.support_radius() / s - 1e-9);

    LatticeSymbol<dim> symbol;
    symbol.name    = "sph";
    symbol.spacing = s;
    symbol.period  = s;
    symbol.mass    = {scene.material.density};
    // The centre row of a free box of half-width m cells. Its own support
    // ends reach + 1 cells before the boundary; a scheme whose rows depend
    // on the neighbours' sums (corrections) may need twice that, which the
    // comparison with the neighbours' rows detects.
    // Summation by parts of order q: the boundary closures are q deep, a
    // row of D^T D is interior q / 2 further in and couples q spacings
    // along the axes, so the centre row and its neighbours are interior
    // from m = 5 q / 2 on (10 for order 4, 15 for order 6).
    const bool         sbp = scene.sph.scheme == Scheme::summation_by_parts;
    const unsigned int m0  = sbp ? 5 * scene.sph.sbp_order / 2 : reach + 2;
    for (const unsigned int m : {m0, sbp ? m0 + 2 : 2 * reach + 2})
      {
        Scene box          = scene;
        box.geometry.shape = Shape::box;
        box.geometry.lower_corner.assign(dim, 0.0);
        box.geometry.upper_corner.assign(dim, 2.0 * m * s);
        box.boundary                 = BoundaryParameters();
        box.surface_load.boundary_id = -1;
        box.traction                 = TractionParameters();
        box.receivers.points.clear();
        box.geometry.jitter = 0; // the symbol needs the exact lattice
        // Complete Shepard sums everywhere (the scene's layers may be
        // fewer than the support needs at large h / spacing).
        box.sph.virtual_layers = std::max(box.sph.virtual_layers, reach);
        const Domain<dim>            domain(box);
        const SPHDiscretization<dim> disc(box,
                                          domain,
                                          generate_particles(box, domain));
        // Matrix-free schemes: the rows from operator applications.
        const auto op = create_sph_operator(disc, box.material);
        const BlockSparseMatrix<dim> M  = assemble_operator(*op);
        const auto                  &ps = disc.particles();

        dealii::Point<dim> centre;
        for (unsigned int d = 0; d < dim; ++d)
          centre[d] = m * s;
        const unsigned int a0 = find_particle(ps, centre, 1e-9 * s);
        AssertThrow(a0 != numbers_invalid, dealii::ExcInternalError());

        std::map<std::array<long, dim>, std::array<double, dim * dim>> row;
        double scale = 0;
        symbol.entries.clear();
        for (unsigned int k = M.row_start[a0]; k < M.row_start[a0 + 1]; ++k)
          {
            typename LatticeSymbol<dim>::Entry e;
            e.row_type = e.col_type = 0;
            for (unsigned int d = 0; d < dim; ++d)
              e.offset[d] = ps.position[M.col[k]][d] - ps.position[a0][d];
            std::copy(M.block(k), M.block(k) + dim * dim, e.block.begin());
            for (const double v : e.block)
              scale = std::max(scale, std::abs(v));
            row[lattice_key<dim>(e.offset, s)] = e.block;
            symbol.entries.push_back(e);
          }

        // The rows of the 2 dim lattice neighbours, block by block.
        double defect = 0;
        for (unsigned int d = 0; d < dim; ++d)
          for (const double sign : {-1.0, 1.0})
            {
              dealii::Point<dim> x = centre;
              x[d] += sign * s;
              const unsigned int a = find_particle(ps, x, 1e-9 * s);
              AssertThrow(a != numbers_invalid, dealii::ExcInternalError());
              unsigned int n_found = 0;
              for (unsigned int k = M.row_start[a]; k < M.row_start[a + 1]; ++k)
                {
                  std::array<double, dim> r;
                  for (unsigned int c = 0; c < dim; ++c)
                    r[c] = ps.position[M.col[k]][c] - ps.position[a][c];
                  const auto it = row.find(lattice_key<dim>(r, s));
                  if (it == row.end())
                    {
                      defect = std::max(defect, 1.0);
                      continue;
                    }
                  ++n_found;
                  for (unsigned int i = 0; i < dim * dim; ++i)
                    defect =
                      std::max(defect,
                               std::abs(M.block(k)[i] - it->second[i]) / scale);
                }
              if (n_found != row.size())
                defect = std::max(defect, 1.0);
            }
        symbol.invariance_defect = defect;
        if (defect < 1e-10)
          break;
      }
    return symbol;
  }

  template <int dim>
  LatticeSymbol<dim>
  fem_lattice_symbol(const Material    &material,
                     const double       node_spacing,
                     const unsigned int degree)
  {
    AssertThrow(degree == 1 || degree == 2, dealii::ExcNotImplemented());
    const unsigned int  p  = degree;
    const double        hc = p * node_spacing;
    std::vector<double> xi, w;
    if (p == 1)
      xi = {0.0, 1.0}, w = {0.5, 0.5};
    else
      xi = {0.0, 0.5, 1.0}, w = {1.0 / 6, 2.0 / 3, 1.0 / 6};
    const unsigned int n1 = p + 1;
    // D[q][i] = l_i'(xi_q) of the Lagrange basis on the Gauss-Lobatto
    // nodes (which are also the quadrature points).
    std::vector<std::vector<double>> D(n1, std::vector<double>(n1, 0.0));
    for (unsigned int q = 0; q < n1; ++q)
      for (unsigned int i = 0; i < n1; ++i)
        for (unsigned int m = 0; m < n1; ++m)
          if (m != i)
            {
              double prod = 1.0 / (xi[i] - xi[m]);
              for (unsigned int j = 0; j < n1; ++j)
                if (j != i && j != m)
                  prod *= (xi[q] - xi[j]) / (xi[i] - xi[j]);
              D[q][i] += prod;
            }
    unsigned int n_loc = 1, n_types = 1;
    for (unsigned int d = 0; d < dim; ++d)
      n_loc *= n1, n_types *= p;
    const auto digits = [n1](unsigned int i) {
      std::array<unsigned int, dim> a;
      for (unsigned int d = 0; d < dim; ++d, i /= n1)
        a[d] = i % n1;
      return a;
    };
    // grad N_i at quadrature point q.
    const auto grad = [&](unsigned int i, unsigned int q) {
      const auto              ii = digits(i), qq = digits(q);
      std::array<double, dim> g;
      for (unsigned int d = 0; d < dim; ++d)
        {
          g[d] = D[qq[d]][ii[d]] / hc;
          for (unsigned int e = 0; e < dim; ++e)
            if (e != d && qq[e] != ii[e])
              g[d] = 0;
        }
      return g;
    };
    const double lambda = material.lame_lambda, mu = material.lame_mu;

    LatticeSymbol<dim> symbol;
    symbol.name    = p == 1 ? "fem_q1" : "fem_q2";
    symbol.spacing = node_spacing;
    symbol.period  = hc;
    symbol.mass.assign(n_types, 0.0);
    const auto type_of = [&](unsigned int i) {
      const auto   ii = digits(i);
      unsigned int t = 0, f = 1;
      for (unsigned int d = 0; d < dim; ++d, f *= p)
        t += (ii[d] % p) * f;
      return t;
    };
    for (unsigned int i = 0; i < n_loc; ++i)
      {
        double m = material.density;
        for (unsigned int d = 0; d < dim; ++d)
          m *= hc * w[digits(i)[d]];
        symbol.mass[type_of(i)] += m;
      }
    for (unsigned int i = 0; i < n_loc; ++i)
      for (unsigned int j = 0; j < n_loc; ++j)
        {
          typename LatticeSymbol<dim>::Entry e;
          e.row_type = type_of(i);
          e.col_type = type_of(j);
          for (unsigned int d = 0; d < dim; ++d)
            e.offset[d] =
              (double(digits(j)[d]) - double(digits(i)[d])) * node_spacing;
          e.block.fill(0.0);
          for (unsigned int q = 0; q < n_loc; ++q)
            {
              double wq = 1;
              for (unsigned int d = 0; d < dim; ++d)
                wq *= hc * w[digits(q)[d]];
              const auto gi = grad(i, q), gj = grad(j, q);
              double     dot = 0;
              for (unsigned int d = 0; d < dim; ++d)
                dot += gi[d] * gj[d];
              // K_(i,c)(j,e) = lambda d_c N_i d_e N_j + mu d_e N_i d_c N_j
              //              + mu delta_ce grad N_i . grad N_j;
              // the operator is -K.
              for (unsigned int c = 0; c < dim; ++c)
                for (unsigned int f = 0; f < dim; ++f)
                  e.block[c * dim + f] -=
                    wq * (lambda * gi[c] * gj[f] + mu * gi[f] * gj[c] +
                          (c == f ? mu * dot : 0.0));
            }
          symbol.entries.push_back(e);
        }
    return symbol;
  }

  // ---------------------------------------------------------------------
  // Zone scan

  template <int dim>
  ZoneScan<dim>
  scan_zone(const LatticeSymbol<dim> &symbol,
            unsigned int              samples,
            const double              relative_threshold)
  {
    samples += samples % 2;
    const double  kz = M_PI / symbol.period;
    ZoneScan<dim> scan;
    scan.threshold      = relative_threshold;
    scan.max_eigenvalue = -1e300;
    scan.min_eigenvalue = 1e300;

    std::vector<std::vector<Complex>>    all;
    std::vector<std::array<double, dim>> where;
    std::array<unsigned int, dim>        idx;
    idx.fill(0);
    idx[0] = samples / 2;
    std::vector<Complex> values;
    while (true)
      {
        std::array<double, dim> k;
        for (unsigned int d = 0; d < dim; ++d)
          k[d] = kz * (2.0 * idx[d] / samples - 1.0);
        eigen_decomposition<dim>(symbol, k, values, nullptr);
        for (const auto &v : values)
          {
            if (v.real() > scan.max_eigenvalue)
              scan.max_eigenvalue = v.real(), scan.k_max = k;
            if (v.real() < scan.min_eigenvalue)
              scan.min_eigenvalue = v.real(), scan.k_min = k;
          }
        all.push_back(values);
        where.push_back(k);
        unsigned int d = 0;
        for (; d < dim; ++d)
          if (++idx[d] <= samples)
            break;
          else
            idx[d] = d == 0 ? samples / 2 : 0;
        if (d == dim)
          break;
      }
    scan.n_samples = all.size();

    // Pattern search from the best samples, inside the zone.
    const auto refine =
      [&](std::array<double, dim> &k, double &best, const double sign) {
        double step = kz / samples;
        for (unsigned int it = 0; it < 200 && step > 1e-10 * kz; ++it)
          {
            bool improved = false;
            for (unsigned int d = 0; d < dim; ++d)
              for (const double dir : {-1.0, 1.0})
                {
                  auto trial     = k;
                  trial[d]       = std::clamp(trial[d] + dir * step, -kz, kz);
                  const auto   f = symbol.frequencies_squared(trial);
                  const double v = sign > 0 ? f.back() : f.front();
                  if (sign * v > sign * best)
                    best = v, k = trial, improved = true;
                }
            if (!improved)
              step *= 0.5;
          }
      };
    refine(scan.k_max, scan.max_eigenvalue, 1.0);
    refine(scan.k_min, scan.min_eigenvalue, -1.0);

    const double threshold = relative_threshold * scan.max_eigenvalue;
    for (unsigned int i = 0; i < all.size(); ++i)
      for (const auto &v : all[i])
        if (v.real() < -threshold || std::abs(v.imag()) > threshold)
          {
            ++scan.growing_modes;
            if (growth_rate(v) > scan.max_growth_rate)
              scan.max_growth_rate = growth_rate(v), scan.k_growth = where[i];
          }
    if (scan.min_eigenvalue < -threshold &&
        std::sqrt(-scan.min_eigenvalue) > scan.max_growth_rate)
      {
        scan.max_growth_rate = std::sqrt(-scan.min_eigenvalue);
        scan.k_growth        = scan.k_min;
      }
    return scan;
  }

  // ---------------------------------------------------------------------
  // Dispersion

  template <int dim>
  std::vector<DispersionRow>
  dispersion_rows(const LatticeSymbol<dim>  &symbol,
                  const Material            &material,
                  const std::vector<double> &wavenumbers)
  {
    std::vector<DispersionRow> rows;
    const double cp = material.p_wave_speed(), cs = material.s_wave_speed();
    for (const auto &[name, dir] : lattice_directions<dim>())
      for (const double k : wavenumbers)
        {
          std::array<double, dim> kv;
          for (unsigned int d = 0; d < dim; ++d)
            kv[d] = k * dir[d];
          const auto branches = symbol.acoustic_branches(kv);
          for (unsigned int b = 0; b < dim; ++b)
            {
              // The two shear branches differ only along [110] in 3D.
              if (dim == 3 && b == 2 && name != "110")
                continue;
              const double lambda = branches[b];
              const double c =
                (lambda >= 0 ? 1.0 : -1.0) * std::sqrt(std::abs(lambda)) / k;
              const double exact = b == 0 ? cp : cs;
              rows.push_back({symbol.name,
                              name,
                              b == 0 ? "P" : (b == 1 ? "S" : "S2"),
                              k,
                              2 * M_PI / (k * symbol.spacing),
                              c,
                              exact,
                              (c - exact) / exact});
            }
        }
    return rows;
  }

  // ---------------------------------------------------------------------
  // Small box

  Scene
  small_box_scene(const Scene       &scene,
                  const unsigned int n,
                  const bool         scene_boundaries)
  {
    Scene              box = scene;
    const double       s   = scene.sph.particle_spacing;
    const unsigned int dim = scene.dimension;
    // The summation-by-parts closures need at least 8 (order 4) or 14
    // (order 6) spacings per side.
    const unsigned int particles =
      scene.sph.scheme == Scheme::summation_by_parts
        ? std::max(n, SBPDerivative::minimum_spacings(scene.sph.sbp_order) + 1)
        : n;
    box.geometry.shape = Shape::box;
    box.geometry.lower_corner.assign(dim, 0.0);
    box.geometry.upper_corner.assign(dim, (particles - 1) * s);
    BoundaryParameters b;
    for (unsigned int id = 0; id < 2 * dim; ++id)
      switch (scene_boundaries ? scene.boundary.kind(id) : BoundaryKind::free)
        {
          case BoundaryKind::free:
            b.free_ids.push_back(id);
            break;
          case BoundaryKind::fixed:
            b.fixed_ids.push_back(id);
            break;
          case BoundaryKind::transmitting:
            b.transmitting_ids.push_back(id);
            break;
        }
    b.fixed_displacement = dim == 2 ? "0; 0" : "0; 0; 0";
    box.boundary         = b;
    // No load, but its face keeps the closure the scene's operator has
    // there (SPHDiscretization: the optimised one on the loaded free face).
    box.surface_load.amplitude = 0;
    box.traction               = TractionParameters();
    box.receivers.points.clear();
    box.output.energy_interval   = 0;
    box.output.snapshot_interval = 0;
    return box;
  }

  template <int dim>
  BoxSpectrum
  box_spectrum(const Scene            &box,
               const std::string      &method,
               const StabilityOptions &options)
  {
    const Domain<dim> domain(box);
    // The generator's jitter (off-boundary particles only, so the faces
    // stay faces); options.jitter overrides the scene's.
    Scene jittered = box;
    if (options.jitter > 0)
      jittered.geometry.jitter = options.jitter;
    const SPHDiscretization<dim> disc(box,
                                      domain,
                                      generate_particles(jittered, domain));
    const auto                   op = create_sph_operator(disc, box.material);
    const Dashpots<dim>          dashpots(box, disc);
    const auto                  &ps  = disc.particles();
    const BlockSparseMatrix<dim> M   = assemble_operator(*op);
    const double                 rho = box.material.density;
    const unsigned int           np  = disc.n_particles();

    // Fixed particles carry no unknowns (u = 0 there).
    std::vector<int> dof(np, -1);
    unsigned int     n_free = 0;
    for (unsigned int a = 0; a < np; ++a)
      {
        bool fixed = false;
        for (unsigned int p = ps.patch_start[a]; p < ps.patch_start[a + 1]; ++p)
          fixed = fixed || box.boundary.kind(ps.patches[p].boundary_id) ==
                             BoundaryKind::fixed;
        if (!fixed)
          dof[a] = n_free++;
      }
    const unsigned int n = n_free * dim;

    dealii::LAPACKFullMatrix<double> A(n, n);
    for (unsigned int a = 0; a < np; ++a)
      if (dof[a] >= 0)
        for (unsigned int k = M.row_start[a]; k < M.row_start[a + 1]; ++k)
          if (dof[M.col[k]] >= 0)
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                A(dof[a] * dim + i, dof[M.col[k]] * dim + j) =
                  M.block(k)[i * dim + j] / rho;
    // A scheme that is symmetric in the volume inner product (weak form,
    // summation by parts) with symmetric semidefinite dashpot blocks: the
    // energy 1/2 (v . V v - u . V A u) cannot grow when V A is symmetric
    // and has no positive eigenvalue, so the symmetric eigenvalues of
    // V^(1/2) A V^(-1/2) decide growth, damped or not (Eigen's dense
    // symmetric solver: a 15^3 box, 10125 unknowns, in minutes where the
    // general one of the damped first-order system would take hours).
    if (op->volume_symmetric() && !(box.sph.stabilization > 0))
      {
        const auto         &V = disc.volume();
        std::vector<double> root(n, 0.0);
        for (unsigned int a = 0; a < np; ++a)
          if (dof[a] >= 0)
            for (unsigned int i = 0; i < dim; ++i)
              root[dof[a] * dim + i] = std::sqrt(V[a]);
        Eigen::MatrixXd S(n, n);
        double          asymmetry = 0, size = 0;
        for (unsigned int i = 0; i < n; ++i)
          for (unsigned int j = 0; j < n; ++j)
            S(i, j) = root[i] * A(i, j) / root[j];
        for (unsigned int i = 0; i < n; ++i)
          for (unsigned int j = 0; j < i; ++j)
            {
              asymmetry = std::max(asymmetry, std::abs(S(i, j) - S(j, i)));
              size      = std::max(size, std::abs(S(i, j)));
            }
        bool psd_dashpots = true;
        for (const auto &row : dashpots.rows())
          {
            Eigen::Matrix<double, dim, dim> Dm;
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                Dm(i, j) = row.D[i][j];
            psd_dashpots = psd_dashpots &&
                           (Dm - Dm.transpose()).norm() <= 1e-12 * Dm.norm() &&
                           Eigen::SelfAdjointEigenSolver<decltype(Dm)>(Dm)
                               .eigenvalues()[0] >= -1e-12 * Dm.norm();
          }
        if (asymmetry <= 1e-12 * size && psd_dashpots)
          {
            const Eigen::VectorXd l =
              Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                S,
                Eigen::EigenvaluesOnly)
                .eigenvalues();
            BoxSpectrum result;
            result.symmetric          = true;
            result.n_dofs             = n;
            result.row.method         = method;
            const double max_abs      = l.cwiseAbs().maxCoeff();
            result.row.max_eigenvalue = max_abs;
            result.row.dt_max         = 2 / std::sqrt(max_abs);
            result.threshold = options.box_threshold * std::sqrt(max_abs);
            result.smallest_magnitude = l.cwiseAbs().minCoeff();
            for (unsigned int i = 0; i < n; ++i)
              {
                result.n_near_zero += std::abs(l[i]) < 1e-8 * max_abs;
                // u'' = A u: the pair +-sqrt(l), real for l > 0.
                const double re = l[i] > 0 ? std::sqrt(l[i]) : 0.0;
                if (re > result.threshold)
                  {
                    ++result.row.growing_modes;
                    result.row.max_growth_rate =
                      std::max(result.row.max_growth_rate, re);
                  }
              }
            return result;
          }
      }

    dealii::LAPACKFullMatrix<double> system;
    const double                     stab =
      box.sph.stabilization > 0
                            ? box.sph.stabilization * box.material.p_wave_speed() / box.sph.h()
                            : 0.0;
    const bool damped = dashpots.active() || stab > 0;
    if (damped)
      {
        system.reinit(2 * n, 2 * n);
        for (unsigned int i = 0; i < n; ++i)
          {
            system(i, n + i) = 1.0;
            for (unsigned int j = 0; j < n; ++j)
              system(n + i, j) = A(i, j);
          }
        for (const auto &row : dashpots.rows())
          if (dof[row.a] >= 0)
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                system(n + dof[row.a] * dim + i, n + dof[row.a] * dim + j) =
                  -row.D[i][j] / rho;
        // The MLS-residual damping beta (c_p / h) R (SPH/Stabilization).
        if (stab > 0)
          {
            const auto &phi = op->reproducing_weights();
            for (unsigned int a = 0; a < np; ++a)
              if (dof[a] >= 0)
                {
                  for (unsigned int k = op->row_start()[a];
                       k < op->row_start()[a + 1];
                       ++k)
                    if (dof[op->col()[k]] >= 0)
                      for (unsigned int i = 0; i < dim; ++i)
                        system(n + dof[a] * dim + i,
                               n + dof[op->col()[k]] * dim + i) +=
                          stab * phi[k];
                  for (unsigned int i = 0; i < dim; ++i)
                    system(n + dof[a] * dim + i, n + dof[a] * dim + i) -= stab;
                }
          }
      }

    A.compute_eigenvalues(false, false);
    BoxSpectrum result;
    result.n_dofs     = n;
    result.row.method = method;
    double max_abs    = 0;
    for (unsigned int i = 0; i < n; ++i)
      max_abs = std::max(max_abs, std::abs(A.eigenvalue(i)));
    result.row.max_eigenvalue = max_abs;
    result.row.dt_max         = 2 / std::sqrt(max_abs);
    result.threshold          = options.box_threshold * std::sqrt(max_abs);
    result.smallest_magnitude = 1e300;
    for (unsigned int i = 0; i < n; ++i)
      {
        const Complex l = A.eigenvalue(i);
        result.n_near_zero += std::abs(l) < 1e-8 * max_abs;
        result.n_complex += std::abs(l.imag()) > 1e-8 * max_abs;
        result.smallest_magnitude =
          std::min(result.smallest_magnitude, std::abs(l));
        if (!damped)
          {
            // u'' = A u: the pair +-sqrt(l); sqrt has a real part >= 0.
            const double re = std::sqrt(l).real();
            if (re > result.threshold)
              {
                ++result.row.growing_modes;
                result.row.max_growth_rate =
                  std::max(result.row.max_growth_rate, re);
              }
          }
      }
    if (damped)
      {
        system.compute_eigenvalues(false, false);
        for (unsigned int i = 0; i < 2 * n; ++i)
          {
            const double re = system.eigenvalue(i).real();
            if (re > result.threshold)
              {
                ++result.row.growing_modes;
                result.row.max_growth_rate =
                  std::max(result.row.max_growth_rate, re);
              }
          }
      }
    return result;
  }

  template <int dim>
  BoxRun
  box_run(const Scene       &box,
          const std::string &case_name,
          const double       dt_fraction,
          const unsigned int steps,
          const double       given_bound)
  {
    Scene sc          = box;
    sc.time.time_step = 0;
    sc.time.end_time  = 1.0;
    const Domain<dim> domain(sc);
    double            bound = given_bound;
    if (!(bound > 0))
      {
        const SPHSolver<dim> probe(sc, domain);
        bound = probe.time_step_bound();
      }
    sc.time.time_step       = dt_fraction * bound;
    sc.time.force_time_step = true;
    sc.time.end_time        = steps * sc.time.time_step;
    SPHSolver<dim> solver(sc, domain);

    BoxRun run;
    run.case_name        = case_name;
    run.dt_fraction      = dt_fraction;
    run.dt               = solver.time_step();
    run.dt_bound         = bound;
    run.filter           = sc.sph.filter_coefficient;
    const unsigned int n = solver.discretization().n_particles() * dim;
    std::mt19937       rng(20260602);
    std::normal_distribution<double> g;
    std::vector<double>              u0(n), v0(n, 0.0);
    for (auto &x : u0)
      x = g(rng);
    solver.set_state(u0, v0);
    // An energy-like norm: omega_max^2 |u|^2 + |v|^2 (omega_max^2 is the
    // largest eigenvalue, whatever the integrator's bound in terms of it).
    const double w2   = solver.largest_eigenvalue();
    const auto   norm = [&]() {
      double s = 0;
      for (unsigned int i = 0; i < n; ++i)
        s += w2 * solver.displacement()[i] * solver.displacement()[i] +
             solver.velocity()[i] * solver.velocity()[i];
      return std::sqrt(s);
    };
    double       early = 0, late = 0, first = 0;
    unsigned int s = 0;
    for (; s < steps; ++s)
      {
        solver.advance(false);
        const double x = norm();
        if (s == 0)
          first = x;
        if (!std::isfinite(x) || x > 1e100 * first)
          {
            late = std::isfinite(x) ? x : 1e300;
            break;
          }
        if (s >= steps / 4 && s < steps / 2)
          early = std::max(early, x);
        if (s >= 3 * steps / 4)
          late = std::max(late, x);
      }
    run.steps         = std::min(s + 1, steps);
    run.amplification = late / first;
    if (s < steps)
      run.growth_rate = std::log(late / first) / (run.steps * run.dt);
    else
      run.growth_rate = std::log(late / early) / (0.5 * steps * run.dt);
    // Bounded: no more than a factor 10 over the run (an undamped stable
    // run oscillates; energy exchange between modes stays O(1)).
    run.stable = std::isfinite(late) && run.amplification < 10.0;
    return run;
  }

  void
  check_analyzable(const Scene &scene)
  {
    if (scene.run_sph)
      return;
    const bool mesh = scene.geometry.shape != Shape::box;
    if (mesh || scene.fem.polynomial_degree > 2)
      scene.fail(mesh ? "Geometry" : "FEM",
                 mesh ? "Shape" : "Polynomial degree",
                 "--analyze of a scene with Methods = fem analyses the "
                 "lumped FEM of degree 1 or 2 on a box's lattice (this "
                 "scene: " +
                   (mesh ? std::string("a Gmsh mesh")
                         : "degree " +
                             std::to_string(scene.fem.polynomial_degree)) +
                   "); the run itself has no such limit.");
  }

  // ---------------------------------------------------------------------
  // The analysis

  template <int dim>
  StabilityReport
  analyze_stability(const Scene            &scene,
                    const StabilityOptions &options,
                    std::ostream           &log)
  {
    using clock      = std::chrono::steady_clock;
    const auto start = clock::now();
    const auto since = [&]() {
      return std::chrono::duration<double>(clock::now() - start).count();
    };
    StabilityReport report;
    // A scene without SPH gets its FEM's symbol alone, at its node spacing
    // (cell size / degree); with SPH the lumped Q1 and Q2 symbols on the
    // particle lattice stand beside the SPH's for comparison.
    const double   cell = scene.fem.cell_size > 0 ? scene.fem.cell_size
                                                  : scene.sph.particle_spacing;
    const double   s    = scene.run_sph ? scene.sph.particle_spacing
                                        : cell / scene.fem.polynomial_degree;
    const unsigned samples =
      options.zone_samples > 0 ? options.zone_samples : (dim == 3 ? 16 : 64);
    log << std::setprecision(6);

    std::vector<double> wavenumbers = {1.0};
    for (const double ppw :
         {2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 16.0, 20.0, 40.0})
      wavenumbers.push_back(2 * M_PI / (ppw * s));
    std::sort(wavenumbers.begin(), wavenumbers.end());

    const auto lattice_row = [&](const LatticeSymbol<dim> &symbol) {
      const auto   scan = scan_zone(symbol, samples, options.lattice_threshold);
      StabilityRow row;
      row.method          = symbol.name;
      row.max_eigenvalue  = scan.max_eigenvalue;
      row.dt_max          = 2 / std::sqrt(scan.max_eigenvalue);
      row.growing_modes   = scan.growing_modes;
      row.max_growth_rate = scan.max_growth_rate;
      report.stability.push_back(row);
      const auto kstr = [&](const std::array<double, dim> &k) {
        std::ostringstream o;
        o << "(";
        for (unsigned int d = 0; d < dim; ++d)
          o << (d ? ", " : "") << k[d] * symbol.period / M_PI;
        return o.str() + ") pi/" + csv_number(symbol.period);
      };
      log << "analysis: " << symbol.name << " lattice symbol: omega^2 in ["
          << scan.min_eigenvalue << ", " << scan.max_eigenvalue
          << "], max at k = " << kstr(scan.k_max) << ", dt_max = " << row.dt_max
          << "; " << scan.growing_modes << " growing of "
          << scan.n_samples * symbol.n_types() * dim << " sampled modes";
      if (scan.growing_modes > 0 || scan.max_growth_rate > 0)
        log << ", fastest rate " << scan.max_growth_rate
            << " at k = " << kstr(scan.k_growth);
      log << "\n";
      for (const auto &r : dispersion_rows(symbol, scene.material, wavenumbers))
        report.dispersion.push_back(r);
    };

    if (!scene.run_sph)
      {
        check_analyzable(scene);
        lattice_row(fem_lattice_symbol<dim>(scene.material,
                                            s,
                                            scene.fem.polynomial_degree));
        log << "analysis: Methods = fem: the FEM's lattice symbol only (Q"
            << scene.fem.polynomial_degree << ", node spacing " << s << ", "
            << since() << " s)\n";
        return report;
      }
    const auto sph = sph_lattice_symbol<dim>(scene);
    if (sph.invariance_defect > 1e-10)
      log << "analysis: warning: the interior SPH row is not translation "
             "invariant (relative defect "
          << sph.invariance_defect << "); the lattice symbol is approximate.\n";
    lattice_row(sph);
    {
      const auto f0 = sph.frequencies_squared(std::array<double, dim>{});
      log << "analysis: sph symbol at k = 0 (a rigid translation): omega^2 = "
          << f0.front() << " .. " << f0.back()
          << (std::abs(f0.back()) > 1e-9 * report.stability[0].max_eigenvalue
                ? " (not zero: a translation feels a force)"
                : "")
          << "\n";
    }
    lattice_row(fem_lattice_symbol<dim>(scene.material, s, 1));
    lattice_row(fem_lattice_symbol<dim>(scene.material, s, 2));
    log << "analysis: fem_q1, fem_q2: lumped FEM with its nodes at the "
           "particle spacing "
        << s << ", to compare with the SPH"
        << (scene.run_fem ? " (not the scene's FEM: a scene with Methods = "
                            "fem alone analyses that)"
                          : "")
        << "\n";
    log << "analysis: lattice symbols done (" << since() << " s)\n";

    if (options.scene_operator)
      {
        const Domain<dim>            domain(scene);
        const SPHDiscretization<dim> disc(scene,
                                          domain,
                                          generate_particles(scene, domain));
        const auto   op  = create_sph_operator(disc, scene.material);
        const double rho = scene.material.density;
        const double l = stable_step_eigenvalue(*op, disc.volume(), rho).value;
        log << "analysis: the scene's operator (" << disc.n_particles()
            << " particles): "
            << (op->volume_symmetric() ? "Lanczos" : "power iteration")
            << " lambda_max = " << l << ", leapfrog dt bound "
            << 2 / std::sqrt(l) << " (lattice " << report.stability[0].dt_max
            << "; without Stabilization the fourth-order step's is sqrt(3) "
               "times longer)\n";
      }

    if (options.box)
      for (const bool with_scene : {false, true})
        {
          const Scene box =
            small_box_scene(scene, options.box_particles, with_scene);
          const auto spec =
            box_spectrum<dim>(box,
                              with_scene ? "sph_box_scene" : "sph_box_free",
                              options);
          report.stability.push_back(spec.row);
          log << "analysis: " << spec.row.method << " (" << spec.n_dofs
              << " unknowns): lambda_max " << spec.row.max_eigenvalue
              << ", dt_max " << spec.row.dt_max << ", "
              << spec.row.growing_modes << " growing modes (real part > "
              << spec.threshold << "), fastest rate "
              << spec.row.max_growth_rate << "; operator: " << spec.n_near_zero
              << " near-zero and " << spec.n_complex
              << " complex eigenvalues, smallest |lambda| "
              << spec.smallest_magnitude << " (" << since() << " s)\n";
        }
    if (options.runs)
      for (const bool with_scene : {false, true})
        {
          const Scene box =
            small_box_scene(scene, options.box_particles, with_scene);
          for (const double f : options.dt_fractions)
            {
              const auto run = box_run<dim>(box,
                                            with_scene ? "scene" : "free",
                                            f,
                                            options.run_steps);
              report.runs.push_back(run);
              log << "analysis: box run (" << run.case_name << ", filter "
                  << run.filter << ") at " << f
                  << " of the solver's bound (its integrator) " << run.dt_bound
                  << ": growth rate " << run.growth_rate << ", amplification "
                  << run.amplification << " in " << run.steps
                  << " steps: " << (run.stable ? "bounded" : "GROWS") << "\n";
              // The spectrum is of the continuous-time system: a run below
              // the bound that grows where it has no growing mode is the
              // time stepping's (the Stabilization's damping is explicit).
              const std::string method =
                with_scene ? "sph_box_scene" : "sph_box_free";
              for (const auto &row : report.stability)
                if (row.method == method && row.growing_modes == 0 &&
                    !run.stable && f < 1)
                  log << "analysis: note: " << method
                      << " has no growing mode, but its steps grow at " << f
                      << " of the bound"
                      << (scene.sph.stabilization > 0
                            ? ": the Stabilization's damping is explicit, "
                              "lagged by half a step, which the spectrum "
                              "does not see"
                            : "")
                      << "; the box runs are the verdict (doc/stability.md, "
                         "section 6).\n";
            }
        }
    return report;
  }

  void
  analyze_scene(const Scene            &scene,
                std::ostream           &log,
                const StabilityOptions &options)
  {
    const StabilityReport report =
      scene.dimension == 2 ? analyze_stability<2>(scene, options, log)
                           : analyze_stability<3>(scene, options, log);
    const std::string dir = scene.output.directory +
                            (scene.output.directory.empty() ? "" : "/") +
                            "analysis";
    std::filesystem::create_directories(dir);
    {
      std::ofstream out(dir + "/stability.csv");
      out << "method,max_eigenvalue,dt_max,growing_modes,max_growth_rate\n";
      for (const auto &r : report.stability)
        out << r.method << "," << csv_number(r.max_eigenvalue) << ","
            << csv_number(r.dt_max) << "," << r.growing_modes << ","
            << csv_number(r.max_growth_rate) << "\n";
      close_checked(out, dir + "/stability.csv");
    }
    {
      std::ofstream out(dir + "/dispersion.csv");
      out << "method,direction,wave,k,particles_per_wavelength,phase_velocity,"
             "exact_velocity,rel_error\n";
      for (const auto &r : report.dispersion)
        out << r.method << "," << r.direction << "," << r.wave << ","
            << csv_number(r.k) << "," << csv_number(r.particles_per_wavelength)
            << "," << csv_number(r.phase_velocity) << ","
            << csv_number(r.exact_velocity) << "," << csv_number(r.rel_error)
            << "\n";
      close_checked(out, dir + "/dispersion.csv");
    }
    // An earlier analysis's box runs are not this one's.
    if (report.runs.empty())
      std::filesystem::remove(dir + "/box_runs.csv");
    else
      {
        std::ofstream out(dir + "/box_runs.csv");
        out << "case,dt_fraction,dt,dt_bound,filter,steps,growth_rate,"
               "amplification,stable\n";
        for (const auto &r : report.runs)
          out << r.case_name << "," << r.dt_fraction << "," << csv_number(r.dt)
              << "," << csv_number(r.dt_bound) << "," << r.filter << ","
              << r.steps << "," << csv_number(r.growth_rate) << ","
              << csv_number(r.amplification) << "," << (r.stable ? 1 : 0)
              << "\n";
        close_checked(out, dir + "/box_runs.csv");
      }
    log << "analysis: wrote " << dir << "/stability.csv, dispersion.csv"
        << (report.runs.empty() ? "" : ", box_runs.csv") << "\n";
  }

#define ELASTOSPH_INSTANTIATE(dim)                                               \
  template struct LatticeSymbol<dim>;                                            \
  template LatticeSymbol<dim>         sph_lattice_symbol<dim>(const Scene &);    \
  template LatticeSymbol<dim>         fem_lattice_symbol<dim>(const Material &,  \
                                                      double,            \
                                                      unsigned int);     \
  template ZoneScan<dim>              scan_zone<dim>(const LatticeSymbol<dim> &, \
                                        unsigned int,               \
                                        double);                    \
  template std::vector<DispersionRow> dispersion_rows<dim>(                      \
    const LatticeSymbol<dim> &,                                                  \
    const Material &,                                                            \
    const std::vector<double> &);                                                \
  template BoxSpectrum     box_spectrum<dim>(const Scene &,                      \
                                         const std::string &,                \
                                         const StabilityOptions &);          \
  template BoxRun          box_run<dim>(const Scene &,                           \
                               const std::string &,                     \
                               double,                                  \
                               unsigned int,                            \
                               double);                                 \
  template StabilityReport analyze_stability<dim>(const Scene &,                 \
                                                  const StabilityOptions &,      \
                                                  std::ostream &);

  ELASTOSPH_INSTANTIATE(2)
  ELASTOSPH_INSTANTIATE(3)
#undef ELASTOSPH_INSTANTIATE
} // namespace elastosph
