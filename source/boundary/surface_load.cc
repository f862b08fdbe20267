#include <elastosph/base/before_start.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/base/text.h>
#include <elastosph/boundary/surface_load.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/sph_discretization.h>

#include <deal.II/base/function_parser.h>
#include <deal.II/base/quadrature_lib.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace elastosph
{
  namespace
  {
    // The axis of a face normal's dominant component.
    template <int dim>
    unsigned int
    normal_axis(const dealii::Tensor<1, dim> &n)
    {
      unsigned int axis = 0;
      for (unsigned int d = 1; d < dim; ++d)
        if (std::fabs(n[d]) > std::fabs(n[axis]))
          axis = d;
      return axis;
    }

    // Tangential axes of a face: all axes but normal_axis().
    template <int dim>
    std::vector<unsigned int>
    tangential_axes(const dealii::Tensor<1, dim> &n)
    {
      std::vector<unsigned int> axes;
      for (unsigned int d = 0; d < dim; ++d)
        if (d != normal_axis(n))
          axes.push_back(d);
      return axes;
    }

    // Weights w_i = int_a^b L_i(x) dx of the nodes x_i = x0 + i s,
    // i = 0..n, of the piecewise interpolation of degree p (odd): on each
    // cell the Lagrange polynomial through the p + 1 nearest nodes, moved
    // inwards at the ends of the line. sum_i w_i q(x_i) = int_a^b q for
    // every polynomial q of degree <= p, wherever a and b fall.
    std::vector<double>
    interpolation_weights(const double       x0,
                          const double       s,
                          const unsigned int n,
                          const double       a,
                          const double       b,
                          const unsigned int p)
    {
      // Gauss-Legendre with (p + 1) / 2 points is exact for degree p.
      const dealii::QGauss<1> gauss((p + 1) / 2);
      std::vector<double>     w(n + 1, 0.0);
      for (unsigned int j = 0; j < n; ++j)
        {
          const double lo = std::max(a, x0 + j * s),
                       hi = std::min(b, x0 + (j + 1) * s);
          if (!(hi > lo))
            continue;
          const int first =
            std::clamp(int(j) - int(p - 1) / 2, 0, int(n) - int(p));
          for (unsigned int q = 0; q < gauss.size(); ++q)
            {
              const double xq = lo + (hi - lo) * gauss.point(q)[0];
              const double wq = (hi - lo) * gauss.weight(q);
              for (unsigned int k = 0; k <= p; ++k)
                {
                  double L = 1;
                  for (unsigned int m = 0; m <= p; ++m)
                    if (m != k)
                      L *= (xq - x0 - (first + m) * s) / ((double(k) - m) * s);
                  w[first + k] += wq * L;
                }
            }
        }
      return w;
    }

    double
    overlap(const double lo1,
            const double hi1,
            const double lo2,
            const double hi2)
    {
      return std::max(0.0, std::min(hi1, hi2) - std::max(lo1, lo2));
    }
  } // namespace

  template <int dim>
  SurfaceLoad<dim>::SurfaceLoad(const Scene                  &scene,
                                const SPHDiscretization<dim> &disc)
    : disc(disc)
    , particle_quadrature(scene.sph.traction_quadrature ==
                          TractionQuadrature::particle)
  {
    const auto        &ps     = disc.particles();
    const auto        &x      = ps.position;
    const unsigned int n      = disc.n_particles();
    const double       s      = ps.spacing;
    const auto        &load   = scene.surface_load;
    const auto        &tr_ids = scene.traction.boundary_ids;

    // The loaded patches and their traction per unit f(t).
    std::map<unsigned int, unsigned int> patch_index; // global patch -> p
    std::vector<unsigned int>            patch_id;    // p -> boundary id
    dealii::Point<dim>                   c;
    if (load.active())
      for (unsigned int d = 0; d < dim; ++d)
        c[d] = load.center[d];
    double             point_weight_sum = 0;
    dealii::Point<dim> lower = x[0], upper = x[0];
    for (unsigned int b = 0; b < n; ++b)
      for (unsigned int d = 0; d < dim; ++d)
        {
          lower[d] = std::min(lower[d], x[b][d]);
          upper[d] = std::max(upper[d], x[b][d]);
        }
    // Summation by parts: the nodal load of the square is the integral of
    // the traction against the cardinal functions of quintic interpolation
    // on the face lattice, per tangential axis, so that the discrete load
    // has the exact moments of the discontinuous square load up to degree 5
    // (the overlap rule below only up to degree 1; measured on the Lamb
    // scene at spacing 0.125: 0.0338 -> 0.0152 at the load centre,
    // doc/theory.md section 4).
    const bool interpolated = scene.sph.scheme == Scheme::summation_by_parts &&
                              load.active() && load.half_width > 0;
    constexpr unsigned int           degree = 5;
    std::vector<std::vector<double>> axis_weights(dim);
    if (interpolated)
      for (unsigned int d = 0; d < dim; ++d)
        axis_weights[d] =
          interpolation_weights(lower[d],
                                s,
                                std::lround((upper[d] - lower[d]) / s),
                                c[d] - load.half_width,
                                c[d] + load.half_width,
                                degree);
    for (unsigned int b = 0; b < n; ++b)
      for (unsigned int q = ps.patch_start[b]; q < ps.patch_start[b + 1]; ++q)
        {
          const unsigned int id = ps.patches[q].boundary_id;
          const bool         by_load =
            load.active() && static_cast<int>(id) == load.boundary_id;
          const bool by_expr = std::count(tr_ids.begin(), tr_ids.end(), id) > 0;
          if (!by_load && !by_expr)
            continue;
          const auto             normal = disc.patch_normal(q);
          dealii::Tensor<1, dim> t;
          if (by_load)
            {
              double share = 0;
              if (interpolated)
                {
                  share = 1.0 / disc.patch_area()[q];
                  for (const unsigned int d : tangential_axes(normal))
                    share *=
                      axis_weights[d][std::lround((x[b][d] - lower[d]) / s)];
                }
              else if (load.half_width > 0)
                {
                  // Patch rectangle: x_b -+ s/2 along the face, clipped
                  // to the particles' bounding box (the face's extent),
                  // if the square reaches the face along its normal (a
                  // Gmsh face off the Center was loaded as if it were on
                  // it; the FEM's quadrature points take the same test).
                  const unsigned int n = normal_axis(normal);
                  share = std::fabs(x[b][n] - c[n]) > load.half_width + 1e-9 * s
                            ? 0.0
                            : 1.0;
                  for (const unsigned int d : tangential_axes(normal))
                    {
                      const double lo = std::max(x[b][d] - 0.5 * s, lower[d]);
                      const double hi = std::min(x[b][d] + 0.5 * s, upper[d]);
                      share *= overlap(lo,
                                       hi,
                                       c[d] - load.half_width,
                                       c[d] + load.half_width) /
                               (hi - lo);
                    }
                }
              else
                {
                  const double w = disc.kernel().value(x[b].distance(c)) *
                                   disc.patch_area()[q];
                  share = w; // normalised below
                  point_weight_sum += w;
                }
              // Vertical, (0, 0, -A f) on every face, as the FEM's load
              // and the Lamb solution (it pushes into the body on the top
              // face; it used to follow the face normal here only).
              t[dim - 1] = -load.amplitude * share;
            }
          patch_index[q] = patch_particle.size();
          patch_particle.push_back(b);
          patch_id.push_back(id);
          patch_area.push_back(disc.patch_area()[q]);
          square_traction.push_back(t);
          expression_patch.push_back(by_expr);
        }
    if (load.active() && load.half_width == 0)
      {
        if (!(point_weight_sum > 0))
          scene.fail("Surface load",
                     "Center",
                     "no particle of boundary id " +
                       std::to_string(load.boundary_id) +
                       " lies within the kernel support of the point force.");
        // Point force: T_p A_p = F w_p / sum w.
        for (unsigned int p = 0; p < square_traction.size(); ++p)
          square_traction[p] *= 1.0 / (point_weight_sum * patch_area[p]);
      }
    if (load.active() && load.half_width > 0 && load.amplitude != 0)
      {
        // A square off the loaded faces would run with no load at all (a
        // Center on a face of another id, on a Gmsh mesh).
        double total = 0;
        for (unsigned int p = 0; p < square_traction.size(); ++p)
          total += std::fabs(square_traction[p][dim - 1]) * patch_area[p];
        if (!(total > 0))
          scene.fail("Surface load",
                     "Center",
                     format_point(&c[0], dim) + " with Half width " +
                       format_number(load.half_width) +
                       " covers no particle patch of the loaded Boundary id " +
                       std::to_string(load.boundary_id) +
                       "; the square |x - Center|_inf <= Half width must "
                       "meet a face of that id.");
      }
    if (load.active())
      {
        std::string name = load.time_function;
        std::replace(name.begin(), name.end(), ' ', '_');
        history =
          std::make_unique<analytic::TimeHistory>(analytic::parse_time_function(
                                                    name),
                                                  load.pulse_duration);
      }
    if (!tr_ids.empty())
      {
        auto parser = std::make_shared<dealii::FunctionParser<dim>>(dim);
        parser->initialize(dim == 2 ? "x,y,t" : "x,y,z,t",
                           split_list(scene.traction.expression, ';'),
                           expression_constants(),
                           true);
        // A traction that turns non-finite (1 / (t - 0.5)) stops the run
        // naming the entry, not as an energy blow-up of unknown cause.
        const std::string entry =
          scene.source.where("Traction", "Expression") +
          ": entry 'Expression' in subsection 'Traction': '" +
          scene.traction.expression + "'";
        expression = [parser, entry](const dealii::Point<dim> &p,
                                     const double              t) {
          const dealii::Tensor<1, dim> value = continued_before_start(
            [&](const double time) {
              parser->set_time(time);
              dealii::Tensor<1, dim> v;
              for (unsigned int d = 0; d < dim; ++d)
                v[d] = parser->value(p, d);
              return v;
            },
            t);
          for (unsigned int d = 0; d < dim; ++d)
            {
              if (!std::isfinite(value[d]))
                throw InputError(entry + " is not finite at " +
                                 format_point(&p[0], dim) +
                                 " at t = " + format_number(t) +
                                 " (component " + std::to_string(d) + ").");
            }
          return value;
        };
      }
    if (patch_particle.empty())
      return;

    // Rows: every particle with a loaded patch in its support.
    const auto &nb    = disc.neighbors();
    const auto &alpha = disc.alpha();
    own_patch.assign(n, -1);
    for (unsigned int p = 0; p < patch_particle.size(); ++p)
      {
        // T(x_a) of the paper's rule is one traction per particle: at an
        // edge where two loaded faces meet there are two (where one face
        // folds, as on a mesh, one: its first patch's).
        const int first = own_patch[patch_particle[p]];
        if (first >= 0 && patch_id[first] == patch_id[p])
          continue;
        if (particle_quadrature && first >= 0)
          scene.fail("SPH",
                     "Traction quadrature",
                     "particle (T(x_a) sum_b W_ab A_b) takes one traction per "
                     "particle, but the particle at " +
                       format_point(&x[patch_particle[p]][0], dim) +
                       " lies on two loaded faces (Surface load and "
                       "Traction ids that meet); use neighbour, or loaded "
                       "faces that do not meet.");
        own_patch[patch_particle[p]] = p;
      }
    std::vector<std::vector<unsigned int>> patches_of(n);
    for (unsigned int p = 0; p < patch_particle.size(); ++p)
      patches_of[patch_particle[p]].push_back(p);
    const bool nodal =
      scene.sph.traction_quadrature == TractionQuadrature::nodal;
    for (unsigned int a = 0; a < n; ++a)
      {
        Row row{a, {}};
        if (nodal)
          {
            // The weak form's load: the virtual work sum_p A_p T_p . du_b
            // of the traction, as a force per volume at the patch's own
            // particle (its total force is exact).
            for (const unsigned int p : patches_of[a])
              row.weights.emplace_back(p, patch_area[p] / disc.volume()[a]);
            if (!row.weights.empty())
              rows.push_back(std::move(row));
            continue;
          }
        for (unsigned int k = nb.start[a]; k < nb.start[a + 1]; ++k)
          {
            const unsigned int b = nb.index[k];
            if (b >= n)
              continue;
            for (const unsigned int p : patches_of[b])
              row.weights.emplace_back(
                p,
                alpha[a] * disc.kernel().value(x[a].distance(x[b])) *
                  patch_area[p]);
          }
        if (!row.weights.empty() && (!particle_quadrature || own_patch[a] >= 0))
          rows.push_back(std::move(row));
      }
  }

  template <int dim>
  SurfaceLoad<dim>::~SurfaceLoad() = default;

  template <int dim>
  std::vector<dealii::Tensor<1, dim>>
  SurfaceLoad<dim>::patch_tractions(const double t) const
  {
    std::vector<dealii::Tensor<1, dim>> T(patch_particle.size());
    const double                        f = history ? history->value(t) : 0.0;
    for (unsigned int p = 0; p < T.size(); ++p)
      {
        T[p] = f * square_traction[p];
        if (expression_patch[p])
          T[p] += expression(disc.particles().position[patch_particle[p]], t);
      }
    return T;
  }

  template <int dim>
  void
  SurfaceLoad<dim>::add_to(const double t, std::vector<double> &force) const
  {
    if (rows.empty())
      return;
    const auto T = patch_tractions(t);
    for (const auto &row : rows)
      {
        dealii::Tensor<1, dim> F;
        if (particle_quadrature)
          {
            double sum = 0;
            for (const auto &w : row.weights)
              sum += w.second;
            F = sum * T[own_patch[row.a]];
          }
        else
          for (const auto &w : row.weights)
            F += w.second * T[w.first];
        for (unsigned int d = 0; d < dim; ++d)
          force[row.a * dim + d] += F[d];
      }
  }

  template <int dim>
  dealii::Tensor<1, dim>
  SurfaceLoad<dim>::total_patch_force(const double t) const
  {
    dealii::Tensor<1, dim> total;
    const auto             T = patch_tractions(t);
    for (unsigned int p = 0; p < T.size(); ++p)
      total += patch_area[p] * T[p];
    return total;
  }

  template <int dim>
  dealii::Tensor<1, dim>
  SurfaceLoad<dim>::total_particle_force(const double t) const
  {
    std::vector<double> force(disc.n_particles() * dim, 0.0);
    add_to(t, force);
    dealii::Tensor<1, dim> total;
    for (unsigned int a = 0; a < disc.n_particles(); ++a)
      for (unsigned int d = 0; d < dim; ++d)
        total[d] += disc.volume()[a] * force[a * dim + d];
    return total;
  }

  template class SurfaceLoad<2>;
  template class SurfaceLoad<3>;
} // namespace elastosph
