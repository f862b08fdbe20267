// The FEM reference solver: spectral elements (FE_Q on Gauss-Lobatto nodes
// with Gauss-Lobatto quadrature, so the mass is diagonal), explicit central
// differences in the half-step velocity form
//   (M + dt/2 C) v^{n+1/2} = (M - dt/2 C) v^{n-1/2} + dt (F^n - K u^n),
//   u^{n+1} = u^n + dt v^{n+1/2},
// with C the lumped Lysmer-Kuhlemeyer dashpots (a dim x dim block per
// boundary node) plus M d(x) of the damping layer (a diagonal block per node
// in it). See doc/fem.md for the design and the measurements.
#include <elastosph/analytic/time_function.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/base/stop_signal.h>
#include <elastosph/base/text.h>
#include <elastosph/boundary/damping_layer.h>
#include <elastosph/fem/fem_solver.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/mesh_refinement.h>
#include <elastosph/io/energy_series.h>
#include <elastosph/io/receiver_series.h>
#include <elastosph/io/surface_samples.h>
#include <elastosph/scene/scene.h>

#include <deal.II/base/function.h>
#include <deal.II/base/function_parser.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/lac/lapack_full_matrix.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include "elastic_operator.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace elastosph
{
  using fem::VectorType;

  namespace
  {
    std::string
    format_seconds(const double s)
    {
      std::ostringstream out;
      // Three significant digits below 10 s (a small run's 0.04 s is not
      // "0.0 s"), whole seconds above.
      if (s < 10)
        out << std::setprecision(3) << s << " s";
      else
        out << std::fixed << std::setprecision(0) << s << " s";
      return out.str();
    }

    // A std::function as a deal.II Function (for integrate_difference).
    template <int dim>
    class FieldFunction : public dealii::Function<dim>
    {
    public:
      explicit FieldFunction(const typename FEMSolver<dim>::Field &field)
        : dealii::Function<dim>(dim)
        , field(field)
      {}
      double
      value(const dealii::Point<dim> &p,
            const unsigned int        component) const override
      {
        return field(p, component);
      }

    private:
      const typename FEMSolver<dim>::Field &field;
    };

    // "c6 bump" (the scene's spelling) -> analytic::TimeFunction.
    analytic::TimeFunction
    time_function_from_scene(std::string name)
    {
      std::replace(name.begin(), name.end(), ' ', '_');
      return analytic::parse_time_function(name);
    }
    // The first locally owned cell that contains @p p, with the reference
    // coordinates of @p p: first within @p tol relative to the cell size
    // (what the solver always used, so that the cell, and the result, of a
    // point inside stays the same), then within the absolute @p abs_tol of
    // the scene check (1e-9 of the domain diagonal), so that every point
    // the scene accepted is found.
    template <int dim>
    bool
    find_owned_cell(
      const dealii::DoFHandler<dim>                          &dof_handler,
      const dealii::Mapping<dim>                             &mapping,
      const dealii::Point<dim>                               &p,
      const double                                            tol,
      const double                                            abs_tol,
      const MPI_Comm                                          comm,
      typename dealii::DoFHandler<dim>::active_cell_iterator &found,
      dealii::Point<dim>                                     &xi)
    {
      for (const bool absolute : {false, true})
        {
          bool have = false;
          for (const auto &cell : dof_handler.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                auto box = cell->bounding_box();
                box.extend(absolute ? abs_tol : tol * cell->diameter());
                if (!box.point_inside(p))
                  continue;
                try
                  {
                    xi = mapping.transform_real_to_unit_cell(cell, p);
                  }
                catch (
                  const typename dealii::Mapping<dim>::ExcTransformationFailed
                    &)
                  {
                    continue;
                  }
                if (dealii::GeometryInfo<dim>::is_inside_unit_cell(
                      xi,
                      absolute ? abs_tol / cell->minimum_vertex_distance()
                               : tol))
                  {
                    found = cell;
                    have  = true;
                    break;
                  }
              }
          // The second pass only where no rank found it in the first: the
          // owner must not change for points that are inside.
          if (dealii::Utilities::MPI::max(static_cast<int>(have), comm) > 0)
            return have;
        }
      return false;
    }

    // What failed on some ranks stops all of them, with the same error: the
    // lowest failing rank's message goes to every rank (the first prints
    // it), so that none is left waiting in a collective call.
    void
    agree(const MPI_Comm comm, const std::exception_ptr &error)
    {
      const unsigned int n_ranks =
        dealii::Utilities::MPI::n_mpi_processes(comm);
      if (n_ranks == 1)
        {
          if (error)
            std::rethrow_exception(error);
          return;
        }
      const unsigned int rank = dealii::Utilities::MPI::this_mpi_process(comm);
      const unsigned int first =
        dealii::Utilities::MPI::min(error ? rank : n_ranks, comm);
      if (first == n_ranks)
        return;
      // 0: InputError, 1: InstabilityError, 2: anything else.
      std::pair<int, std::string> what(2, "unknown error");
      if (rank == first)
        try
          {
            std::rethrow_exception(error);
          }
        catch (const InputError &e)
          {
            what = {0, e.what()};
          }
        catch (const InstabilityError &e)
          {
            what = {1, e.what()};
          }
        catch (const std::exception &e)
          {
            what = {2, e.what()};
          }
        catch (...)
          {}
      what.first  = dealii::Utilities::MPI::broadcast(comm, what.first, first);
      what.second = dealii::Utilities::MPI::broadcast(comm, what.second, first);
      if (error)
        std::rethrow_exception(error);
      if (what.first == 0)
        throw InputError(what.second);
      if (what.first == 1)
        throw InstabilityError(what.second);
      throw std::runtime_error("rank " + std::to_string(first) + ": " +
                               what.second);
    }
  } // namespace

  std::vector<std::pair<std::string, std::string>>
  FEMSummary::entries() const
  {
    const auto num = [](const double x) {
      std::ostringstream s;
      s << std::setprecision(std::numeric_limits<double>::max_digits10) << x;
      return s.str();
    };
    return {{"degree", std::to_string(degree)},
            {"n_dofs", std::to_string(n_dofs)},
            {"n_cells", std::to_string(n_cells)},
            {"n_ranks", std::to_string(n_ranks)},
            {"cell_size", num(cell_size)},
            {"operator", operator_name},
            {"lambda_max", num(lambda_max)},
            {"stability_bound", num(stability_bound)},
            {"time_step", num(time_step)},
            {"n_steps", std::to_string(n_steps)},
            {"final_time", num(final_time)},
            {"setup_seconds", num(setup_seconds)},
            {"stepping_seconds", num(stepping_seconds)},
            {"output_seconds", num(output_seconds)},
            {"operator_seconds", num(operator_seconds)},
            {"dof_steps_per_second", num(dof_steps_per_second)}};
  }

  void
  FEMSummary::print(std::ostream &log) const
  {
    std::ostringstream out;
    out << "FEM summary: Q" << degree << " (" << operator_name << "), "
        << n_cells << " cells of size " << cell_size << ", " << n_dofs
        << " DoFs, " << n_ranks << " MPI rank" << (n_ranks > 1 ? "s" : "")
        << "\n  dt " << time_step << " (bound 2/sqrt(lambda_max) "
        << stability_bound << ", lambda_max " << lambda_max << "), " << n_steps
        << " steps to t = " << final_time << "\n  wall: setup "
        << format_seconds(setup_seconds) << ", stepping "
        << format_seconds(stepping_seconds) << " (operator "
        << format_seconds(operator_seconds) << "), output "
        << format_seconds(output_seconds) << "; " << std::setprecision(3)
        << dof_steps_per_second / 1e6 << " MDoF steps/s\n";
    log << out.str();
  }

  template <int dim>
  class FEMSolver<dim>::Impl
  {
  public:
    Impl(const Scene &scene, const Domain<dim> &domain, const FEMOptions &o);

    void
    run(std::ostream &log);

    double
    l2_error(const Field &exact) const;

    dealii::Tensor<1, dim>
    total_load(double t);

    // Set-up, in this order.
    void
    make_mesh();
    void
    setup_dofs();
    void
    setup_mass();
    void
    setup_boundaries();
    void
    setup_loads();
    void
    setup_receivers();
    void
    choose_time_step();

    // Pieces of the time loop.
    double
    largest_eigenvalue();
    void
    assemble_traction(double t);
    void
    evaluate_receivers(const VectorType    &vector,
                       std::vector<double> &out) const;
    void
    write_snapshot(const VectorType &velocity, double t);
    [[noreturn]] void
    fail_unstable(unsigned long step, double t, double energy);
    /// Collective: stop with an InputError naming @p entry of
    /// @p subsection if some rank found @p expression non-finite (at its
    /// earliest @p t, at @p x; t infinite where none), with @p context.
    void
    check_finite(double                    t,
                 const dealii::Point<dim> &x,
                 const std::string        &subsection,
                 const std::string        &entry,
                 const std::string        &expression,
                 const std::string        &context) const;
    /// check_finite for Fixed displacement at the nodes of Fixed faces.
    void
    check_fixed_finite(const double t, const dealii::Point<dim> &x) const
    {
      check_finite(t,
                   x,
                   "Boundary conditions",
                   "Fixed displacement",
                   scene.boundary.fixed_displacement,
                   "a node of a Fixed face; the FEM needs it from t = 0 to "
                   "End time + one step, dt = " +
                     format_number(dt));
    }

    const Scene       &scene;
    const Domain<dim> &domain;
    const FEMOptions   options;
    const MPI_Comm     comm;
    const unsigned int rank, n_ranks;
    const unsigned int degree;

    dealii::parallel::distributed::Triangulation<dim> tria;
    dealii::FESystem<dim>                             fe;
    dealii::MappingQ<dim>                             mapping;
    dealii::DoFHandler<dim>                           dof_handler;
    dealii::AffineConstraints<double>                 constraints;
    std::unique_ptr<fem::ElasticOperator>             op;

    /// u^n (ghosts kept up to date), v^{n-1/2}, K u^n, lumped mass, 1/mass.
    VectorType u, v, ku, mass, inv_mass;
    /// Spatial part of the surface load (A included) and the traction.
    VectorType patch_load, traction_load;

    /// Per locally owned DoF: component, support point, kind.
    enum DofKind : unsigned char
    {
      regular,
      damped,
      dirichlet
    };
    std::vector<unsigned char>      component;
    std::vector<dealii::Point<dim>> support_point;
    std::vector<unsigned char>      kind;

    /// A node with dashpots or in the damping layer: its dim DoFs (local
    /// indices), C block, (M + dt/2 C)^-1 and the spring block S = d/2 C_LK
    /// that matches the dashpots to the damped medium (boundary/
    /// damping_layer.h; zero without a layer).
    struct DampedNode
    {
      std::array<unsigned int, dim> dofs;
      dealii::Tensor<2, dim>        damping;
      dealii::Tensor<2, dim>        inverse;
      dealii::Tensor<2, dim>        spring;
      double                        mass;
    };
    /// max_k lambda_max(S_k) / M_k: what the springs can add to
    /// lambda_max(M^-1 K) (Weyl's inequality).
    double                                       spring_eigenvalue_bound = 0;
    std::vector<DampedNode>                      damped_nodes;
    std::vector<unsigned int>                    dirichlet_dofs;
    std::unique_ptr<dealii::FunctionParser<dim>> fixed_displacement;

    bool                                   has_patch = false;
    std::unique_ptr<analytic::TimeHistory> history;

    /// A face with a general traction: values of the cell's shape functions
    /// at the face quadrature points.
    struct TractionFace
    {
      std::vector<unsigned int>       dofs; ///< local indices
      std::vector<unsigned char>      comps;
      std::vector<dealii::Point<dim>> points;
      std::vector<double>             JxW;
      std::vector<double>             shape; ///< [i * n_q + q]
    };
    std::vector<TractionFace>                    traction_faces;
    std::unique_ptr<dealii::FunctionParser<dim>> traction;

    /// Point evaluation at a receiver: sum_i w_i x_{dof_i} per component.
    struct Stencil
    {
      std::vector<unsigned int>  dofs; ///< local indices (ghosts included)
      std::vector<unsigned char> comps;
      std::vector<double>        weights;
    };
    std::vector<Stencil>            stencils; ///< empty on non-owners
    std::vector<dealii::Point<dim>> receiver_points;

    Field initial_displacement, initial_velocity;

    double        lambda_max = 0, bound = 0, dt = 0, time = 0;
    unsigned long n_steps = 0;

    ReceiverSeries<dim> receivers;
    /// Owned vertical DoFs on free faces and their samples (rank 0 holds
    /// all of them after run()).
    std::vector<unsigned int> surface_dofs;
    SurfaceSamples<dim>       surface;
    void
    setup_surface();
    void
                                                gather_surface();
    EnergySeries                                energies;
    FEMSummary                                  summary;
    std::vector<std::pair<double, std::string>> snapshots;
    std::string                                 output_dir;
  };

  template <int dim>
  FEMSolver<dim>::Impl::Impl(const Scene       &scene,
                             const Domain<dim> &domain,
                             const FEMOptions  &o)
    : scene(scene)
    , domain(domain)
    , options(o)
    , comm(MPI_COMM_WORLD)
    , rank(dealii::Utilities::MPI::this_mpi_process(comm))
    , n_ranks(dealii::Utilities::MPI::n_mpi_processes(comm))
    , degree(scene.fem.polynomial_degree)
    , tria(comm)
    , fe(dealii::FE_Q<dim>(dealii::QGaussLobatto<1>(degree + 1)), dim)
    , mapping(1)
  {
    if (options.operator_kind == FEMOperatorKind::matrix_free && degree > 6)
      scene.fail("FEM",
                 "Polynomial degree",
                 "the matrix-free operator supports degrees 1 to 6, got " +
                   std::to_string(degree) + ".");
    dealii::Timer timer;
    make_mesh();
    setup_dofs();
    setup_mass();
    setup_boundaries();
    setup_loads();
    setup_receivers();
    choose_time_step();
    // g at t = 0 and dt, which the start needs, and at the last two steps
    // (the others: run()).
    {
      double             bad = std::numeric_limits<double>::infinity();
      dealii::Point<dim> where;
      for (const unsigned int i : dirichlet_dofs)
        for (const double t : {0., dt, n_steps * dt, (n_steps + 1) * dt})
          {
            fixed_displacement->set_time(t);
            if (!std::isfinite(
                  fixed_displacement->value(support_point[i], component[i])) &&
                t < bad)
              {
                bad   = t;
                where = support_point[i];
              }
          }
      check_fixed_finite(bad, where);
    }
    summary.setup_seconds =
      dealii::Utilities::MPI::max(timer.wall_time(), comm);
  }

  template <int dim>
  std::vector<unsigned int>
  fem_box_subdivisions(const Scene &scene, const Domain<dim> &domain)
  {
    // Cell size 0 means the particle spacing: name the entry in use.
    const bool   own  = scene.fem.cell_size > 0;
    const double size = own ? scene.fem.cell_size : scene.sph.particle_spacing;
    const std::string section = own ? "FEM" : "SPH",
                      entry   = own ? "Cell size" : "Particle spacing";
    const auto n = domain.box_subdivisions(scene, size, section, entry);
    // The Gmsh meshes' cap (geometry/mesh_refinement.h), checked before
    // anything is allocated: 4e6 cells ended in p4est's abort (exit 134)
    // under a 4 GB limit.
    double cells = 1;
    for (const unsigned int k : n)
      cells *= k;
    if (cells > max_refined_cells)
      {
        // The smallest size within the cap, rounded up to two digits.
        const double least =
          size * std::pow(cells / max_refined_cells, 1.0 / dim);
        const double digit = std::pow(10.0, std::floor(std::log10(least)) - 1);
        scene.fail(section,
                   entry,
                   format_number(size) + " gives " + format_number(cells) +
                     " FEM cells, more than the " +
                     format_number(max_refined_cells) +
                     " allowed; use at least " +
                     format_number(std::ceil(least / digit) * digit) +
                     " (a value that divides every side of the box).");
      }
    return n;
  }

  template std::vector<unsigned int>
  fem_box_subdivisions(const Scene &, const Domain<2> &);
  template std::vector<unsigned int>
  fem_box_subdivisions(const Scene &, const Domain<3> &);

  template <int dim>
  void
  FEMSolver<dim>::Impl::make_mesh()
  {
    const double h            = scene.fem.cell_size > 0 ? scene.fem.cell_size
                                                        : scene.sph.particle_spacing;
    const auto   longest_edge = [this]() {
      double longest = 0;
      for (const auto &cell : tria.active_cell_iterators())
        if (cell->is_locally_owned())
          for (unsigned int l = 0; l < cell->n_lines(); ++l)
            longest = std::max(longest, cell->line(l)->diameter());
      return dealii::Utilities::MPI::max(longest, comm);
    };
    if (domain.is_box())
      {
        const auto repetitions = fem_box_subdivisions(scene, domain);
        dealii::GridGenerator::subdivided_hyper_rectangle(tria,
                                                          repetitions,
                                                          domain.lower(),
                                                          domain.upper(),
                                                          true);
      }
    else
      {
        tria.copy_triangulation(domain.coarse_mesh());
        // The cell count predicted before it is allocated, with the SPH
        // mesh generator's cap (geometry/mesh_refinement.h).
        const double           n_coarse = tria.n_global_active_cells();
        const GlobalRefinement plan =
          plan_global_refinement(longest_edge(), n_coarse, h, dim, 1e-10);
        const unsigned int levels = plan.levels;
        if (plan.too_many_cells())
          {
            const bool own = scene.fem.cell_size > 0;
            scene.fail(own ? "FEM" : "SPH",
                       own ? "Cell size" : "Particle spacing",
                       format_number(h) + " needs " + std::to_string(levels) +
                         " global refinements of the Gmsh mesh's " +
                         format_number(n_coarse) + " cells, " +
                         format_number(plan.cells) +
                         " cells, more than the 2e7 allowed; " +
                         (own ? "use a Cell size of" : "set FEM/Cell size to") +
                         " at least " + format_number(plan.finest) + ".");
          }
        // Refine until no cell edge is longer than h (the levels predicted,
        // up to the rounding of the midpoints).
        for (unsigned int level = 0; longest_edge() > h * (1 + 1e-10); ++level)
          {
            AssertThrow(level <= levels + 1,
                        dealii::ExcMessage("FEM mesh: the refinement does not "
                                           "shorten the edges"));
            tria.refine_global(1);
          }
      }
    summary.cell_size = longest_edge();
    summary.n_cells   = tria.n_global_active_cells();
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::setup_dofs()
  {
    dof_handler.reinit(tria);
    dof_handler.distribute_dofs(fe);
    constraints.close();

    const double lambda = scene.material.lame_lambda;
    const double mu     = scene.material.lame_mu;
    if (options.operator_kind == FEMOperatorKind::matrix_free)
      op = fem::make_matrix_free_operator<dim>(mapping,
                                               dof_handler,
                                               constraints,
                                               lambda,
                                               mu);
    else
      op = fem::make_assembled_operator<dim>(mapping,
                                             dof_handler,
                                             constraints,
                                             lambda,
                                             mu);
    for (VectorType *vec :
         {&u, &v, &ku, &mass, &inv_mass, &patch_load, &traction_load})
      op->initialize_dof_vector(*vec);

    // Component and support point of each owned DoF.
    const unsigned int n_owned = u.locally_owned_size();
    component.assign(n_owned, 0);
    support_point.assign(n_owned, dealii::Point<dim>());
    kind.assign(n_owned, regular);
    dealii::FEValues<dim>                        fe_values(mapping,
                                    fe,
                                    dealii::Quadrature<dim>(
                                      fe.get_unit_support_points()),
                                    dealii::update_quadrature_points);
    std::vector<dealii::types::global_dof_index> indices(fe.n_dofs_per_cell());
    const auto &partitioner = *u.get_partitioner();
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          cell->get_dof_indices(indices);
          for (unsigned int i = 0; i < indices.size(); ++i)
            if (partitioner.in_local_range(indices[i]))
              {
                const unsigned int l = partitioner.global_to_local(indices[i]);
                component[l]         = fe.system_to_component_index(i).first;
                support_point[l]     = fe_values.quadrature_point(i);
              }
        }
    summary.degree        = degree;
    summary.n_dofs        = dof_handler.n_dofs();
    summary.n_ranks       = n_ranks;
    summary.operator_name = op->name();
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::setup_mass()
  {
    // Row sums of the Gauss-Lobatto mass matrix; with nodes = quadrature
    // points it is diagonal already, so this is the exact M.
    dealii::FEValues<dim>                        fe_values(mapping,
                                    fe,
                                    dealii::QGaussLobatto<dim>(degree + 1),
                                    dealii::update_values |
                                      dealii::update_JxW_values);
    const unsigned int                           n = fe.n_dofs_per_cell();
    std::vector<dealii::types::global_dof_index> indices(n);
    dealii::Vector<double>                       local(n);
    const double                                 rho = scene.material.density;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          local = 0;
          for (const unsigned int q : fe_values.quadrature_point_indices())
            for (unsigned int i = 0; i < n; ++i)
              local[i] += rho * fe_values.shape_value(i, q) * fe_values.JxW(q);
          cell->get_dof_indices(indices);
          constraints.distribute_local_to_global(local, indices, mass);
        }
    mass.compress(dealii::VectorOperation::add);
    for (unsigned int i = 0; i < mass.locally_owned_size(); ++i)
      inv_mass.local_element(i) = 1. / mass.local_element(i);
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::setup_boundaries()
  {
    using namespace dealii;
    const auto &bc          = scene.boundary;
    const auto &partitioner = *u.get_partitioner();
    const auto  is_in       = [](const std::vector<unsigned int> &ids,
                          const unsigned int               id) {
      return std::find(ids.begin(), ids.end(), id) != ids.end();
    };

    // Dirichlet: every DoF on a Fixed face, imposed nodally. Ghost cells
    // too: an owned DoF at a re-entrant corner or edge may touch a Fixed
    // face only through a cell of another rank (the ghost layer holds every
    // cell that shares a vertex with an owned one).
    std::vector<types::global_dof_index> face_dofs(fe.n_dofs_per_face());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary() && is_in(bc.fixed_ids, face->boundary_id()))
            {
              face->get_dof_indices(face_dofs);
              for (const auto g : face_dofs)
                if (partitioner.in_local_range(g))
                  kind[partitioner.global_to_local(g)] = dirichlet;
            }
    for (unsigned int i = 0; i < kind.size(); ++i)
      if (kind[i] == dirichlet)
        dirichlet_dofs.push_back(i);
    if (!bc.fixed_ids.empty())
      {
        fixed_displacement = std::make_unique<FunctionParser<dim>>(dim);
        fixed_displacement->initialize(dim == 2 ? "x,y,t" : "x,y,z,t",
                                       split_list(bc.fixed_displacement, ';'),
                                       expression_constants(),
                                       true);
      }

    // Lysmer-Kuhlemeyer dashpots, lumped with the Gauss-Lobatto face rule:
    // node k of a transmitting face gets
    //   C_k += w_k rho (c_p n n^T + c_s (I - n n^T)).
    // Blocks are summed in dim vectors (column b of C at the DoF of row a),
    // so contributions from cells of other ranks arrive by compress().
    if (bc.transmitting_ids.empty())
      return;
    const double                rho = scene.material.density;
    const double                cp  = scene.material.p_wave_speed();
    const double                cs  = scene.material.s_wave_speed();
    std::array<VectorType, dim> columns;
    for (auto &c : columns)
      op->initialize_dof_vector(c);
    FEFaceValues<dim>                    fe_face(mapping,
                              fe,
                              QGaussLobatto<dim - 1>(degree + 1),
                              update_values | update_normal_vectors |
                                update_JxW_values);
    const unsigned int                   n = fe.n_dofs_per_cell();
    std::vector<types::global_dof_index> indices(n);
    // A rank that fails here must not leave the others in compress().
    std::exception_ptr error;
    try
      {
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            for (const unsigned int f : cell->face_indices())
              if (cell->at_boundary(f) &&
                  is_in(bc.transmitting_ids, cell->face(f)->boundary_id()))
                {
                  fe_face.reinit(cell, f);
                  cell->get_dof_indices(indices);
                  for (const unsigned int q :
                       fe_face.quadrature_point_indices())
                    {
                      const Tensor<1, dim> nrm = fe_face.normal_vector(q);
                      Tensor<2, dim>       block;
                      for (unsigned int a = 0; a < dim; ++a)
                        for (unsigned int b = 0; b < dim; ++b)
                          block[a][b] =
                            rho * fe_face.JxW(q) *
                            ((cp - cs) * nrm[a] * nrm[b] + (a == b ? cs : 0.));
                      // The node at q: the shape functions that are 1 there.
                      std::array<types::global_dof_index, dim> node;
                      unsigned int                             found = 0;
                      for (unsigned int i = 0; i < n; ++i)
                        if (std::fabs(fe_face.shape_value(i, q) - 1.) < 1e-8)
                          {
                            node[fe.system_to_component_index(i).first] =
                              indices[i];
                            ++found;
                          }
                      AssertThrow(found == dim,
                                  ExcMessage(
                                    "Gauss-Lobatto face node not found"));
                      for (unsigned int a = 0; a < dim; ++a)
                        for (unsigned int b = 0; b < dim; ++b)
                          columns[b](node[a]) += block[a][b];
                    }
                }
      }
    catch (...)
      {
        error = std::current_exception();
      }
    agree(comm, error);
    for (auto &c : columns)
      c.compress(VectorOperation::add);

    // Group the owned DoFs by node. The damping layer adds M_k d(x_k) I to
    // the block of every node in it (the lumped form of rho d v), so layer
    // nodes join the implicit damped rows as well, and on the transmitting
    // faces it adds the spring S_k = d/2 C_k: sigma = -rho C (v + d/2 u) is
    // the outgoing condition of the damped medium to first order in d
    // (the bare dashpot is exact only for d = 0).
    spring_eigenvalue_bound = 0;
    const DampingLayer<dim> layer(scene, domain);
    std::vector<bool>       visited(kind.size(), false);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell->get_dof_indices(indices);
          for (unsigned int i = 0; i < n; ++i)
            {
              if (fe.system_to_component_index(i).first != 0 ||
                  !partitioner.in_local_range(indices[i]))
                continue;
              const unsigned int base = fe.system_to_component_index(i).second;
              DampedNode         node;
              bool               any = false, fixed = false;
              for (unsigned int a = 0; a < dim; ++a)
                {
                  node.dofs[a] = partitioner.global_to_local(
                    indices[fe.component_to_system_index(a, base)]);
                  for (unsigned int b = 0; b < dim; ++b)
                    {
                      node.damping[a][b] =
                        columns[b].local_element(node.dofs[a]);
                      any = any || node.damping[a][b] != 0.;
                    }
                  fixed = fixed || kind[node.dofs[a]] == dirichlet;
                }
              const double d =
                layer.active() ? layer.coefficient(support_point[node.dofs[0]])
                               : 0.;
              if (!(any || d > 0) || fixed || visited[node.dofs[0]])
                continue;
              visited[node.dofs[0]] = true;
              node.mass             = mass.local_element(node.dofs[0]);
              if (d > 0)
                {
                  // S = d/2 C_LK is symmetric positive semidefinite; its
                  // largest eigenvalue is at most its Frobenius norm.
                  node.spring = (0.5 * d) * node.damping;
                  spring_eigenvalue_bound =
                    std::max(spring_eigenvalue_bound,
                             node.spring.norm() / node.mass);
                }
              for (unsigned int a = 0; a < dim; ++a)
                node.damping[a][a] += node.mass * d;
              for (unsigned int a = 0; a < dim; ++a)
                kind[node.dofs[a]] = damped;
              damped_nodes.push_back(node);
            }
        }
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::setup_loads()
  {
    using namespace dealii;
    const auto                          &load        = scene.surface_load;
    const auto                          &partitioner = *u.get_partitioner();
    const unsigned int                   n           = fe.n_dofs_per_cell();
    std::vector<types::global_dof_index> indices(n);
    Vector<double>                       local(n);
    const unsigned int                   vertical = dim - 1;

    has_patch = load.active();
    if (has_patch)
      {
        history =
          std::make_unique<analytic::TimeHistory>(time_function_from_scene(
                                                    load.time_function),
                                                  load.pulse_duration);
        Point<dim> c;
        for (unsigned int d = 0; d < dim; ++d)
          c[d] = load.center[d];
        const double l = load.half_width, A = load.amplitude;
        // The scene checks that the centre is on the loaded face of a box
        // only (simulation.cc); for a mesh the set-up finds out here.
        const double      abs_tol = domain.tolerance();
        const std::string where =
          format_point(&c[0], dim) + " with Half width " + format_number(l);
        if (l > 0)
          {
            // Measure of the loaded part of the id's faces (local).
            double loaded = 0;
            // The patch |x - c|_inf <= l on the faces of the loaded id. On
            // an axis-aligned rectangular face the intersection with the
            // patch is a rectangle: a Gauss rule on it integrates the
            // (polynomial) shape functions exactly, whether or not the mesh
            // is aligned with the patch edge. Other faces get an iterated
            // rule with the indicator at the points (doc/fem.md).
            const QGauss<1>          gauss(degree + 2);
            const QIterated<dim - 1> fallback(QGauss<1>(degree + 1), 16);
            // Built only for a face that is not such a rectangle: for Q4 in
            // 3D its tables hold every shape function at 6400 points on
            // each face (about 100 MB to allocate and clear, 1-2 s of the
            // set-up on this machine), which box meshes never use.
            std::unique_ptr<FEFaceValues<dim>> fe_face;
            for (const auto &cell : dof_handler.active_cell_iterators())
              if (cell->is_locally_owned())
                for (const unsigned int f : cell->face_indices())
                  {
                    if (!cell->at_boundary(f) ||
                        cell->face(f)->boundary_id() !=
                          static_cast<unsigned int>(load.boundary_id))
                      continue;
                    const auto face = cell->face(f);
                    Point<dim> lo = face->vertex(0), hi = face->vertex(0);
                    for (unsigned int k = 1; k < face->n_vertices(); ++k)
                      for (unsigned int d = 0; d < dim; ++d)
                        {
                          lo[d] = std::min(lo[d], face->vertex(k)[d]);
                          hi[d] = std::max(hi[d], face->vertex(k)[d]);
                        }
                    const double tol         = 1e-10 * face->diameter();
                    int          normal_axis = -1, n_flat = 0;
                    for (unsigned int d = 0; d < dim; ++d)
                      if (hi[d] - lo[d] <= tol)
                        {
                          normal_axis = d;
                          ++n_flat;
                        }
                    bool rectangle = n_flat == 1;
                    for (unsigned int k = 0;
                         rectangle && k < face->n_vertices();
                         ++k)
                      for (unsigned int d = 0; d < dim; ++d)
                        if (std::fabs(face->vertex(k)[d] - lo[d]) > tol &&
                            std::fabs(face->vertex(k)[d] - hi[d]) > tol)
                          rectangle = false;
                    local = 0;
                    if (rectangle)
                      {
                        if (std::fabs(lo[normal_axis] - c[normal_axis]) >
                            l + tol)
                          continue;
                        // Intersection box in the tangential axes.
                        std::vector<unsigned int> axes;
                        Point<dim>                a = lo, b = hi;
                        bool                      empty = false;
                        for (unsigned int d = 0; d < dim; ++d)
                          if (static_cast<int>(d) != normal_axis)
                            {
                              axes.push_back(d);
                              a[d]  = std::max(lo[d], c[d] - l);
                              b[d]  = std::min(hi[d], c[d] + l);
                              empty = empty || b[d] - a[d] <= tol;
                            }
                        if (empty)
                          continue;
                        const unsigned int n1       = gauss.size();
                        const unsigned int n_points = dim == 2 ? n1 : n1 * n1;
                        for (unsigned int k = 0; k < n_points; ++k)
                          {
                            Point<dim> x      = a;
                            double     weight = 1;
                            for (unsigned int j = 0; j < axes.size(); ++j)
                              {
                                const unsigned int g = j == 0 ? k % n1 : k / n1;
                                const unsigned int d = axes[j];
                                x[d] = a[d] + (b[d] - a[d]) * gauss.point(g)[0];
                                weight *= (b[d] - a[d]) * gauss.weight(g);
                              }
                            loaded += weight;
                            const Point<dim> xi =
                              mapping.transform_real_to_unit_cell(cell, x);
                            for (unsigned int i = 0; i < n; ++i)
                              if (fe.system_to_component_index(i).first ==
                                  vertical)
                                local[i] -= A * fe.shape_value(i, xi) * weight;
                          }
                      }
                    else
                      {
                        if (!fe_face)
                          fe_face = std::make_unique<FEFaceValues<dim>>(
                            mapping,
                            fe,
                            fallback,
                            update_values | update_quadrature_points |
                              update_JxW_values);
                        fe_face->reinit(cell, f);
                        for (const unsigned int q :
                             fe_face->quadrature_point_indices())
                          {
                            const auto x      = fe_face->quadrature_point(q);
                            bool       inside = true;
                            for (unsigned int d = 0; d < dim; ++d)
                              inside =
                                inside && std::fabs(x[d] - c[d]) <= l + tol;
                            if (!inside)
                              continue;
                            loaded += fe_face->JxW(q);
                            for (unsigned int i = 0; i < n; ++i)
                              if (fe.system_to_component_index(i).first ==
                                  vertical)
                                local[i] -= A * fe_face->shape_value(i, q) *
                                            fe_face->JxW(q);
                          }
                      }
                    cell->get_dof_indices(indices);
                    constraints.distribute_local_to_global(local,
                                                           indices,
                                                           patch_load);
                  }
            // A patch off the loaded faces would run with no load at all.
            if (Utilities::MPI::sum(loaded, comm) == 0.)
              scene.fail("Surface load",
                         "Center",
                         where + " covers no face of the loaded Boundary id " +
                           std::to_string(load.boundary_id) +
                           " of the FEM mesh; the patch |x - Center|_inf <= "
                           "Half width must meet a face of that id.");
          }
        else
          {
            // A point force: F_i = -A phi_i(c) on the vertical component,
            // on the lowest rank whose owned cells contain c.
            typename DoFHandler<dim>::active_cell_iterator found;
            Point<dim>                                     xi;
            const bool         have = find_owned_cell(dof_handler,
                                              mapping,
                                              c,
                                              1e-10,
                                              abs_tol,
                                              comm,
                                              found,
                                              xi);
            const unsigned int owner =
              Utilities::MPI::min(have ? rank : numbers::invalid_unsigned_int,
                                  comm);
            if (owner == numbers::invalid_unsigned_int)
              scene.fail("Surface load",
                         "Center",
                         where +
                           " lies in no cell of the FEM mesh (tolerance " +
                           format_number(abs_tol) + ").");
            // It must lie on a face of the loaded id (within the scene's
            // tolerance), else the force acts inside the solid.
            bool on_face = false;
            for (const auto &cell : dof_handler.active_cell_iterators())
              if (cell->is_locally_owned() && !on_face)
                for (const unsigned int f : cell->face_indices())
                  {
                    if (!cell->at_boundary(f) ||
                        cell->face(f)->boundary_id() !=
                          static_cast<unsigned int>(load.boundary_id))
                      continue;
                    auto box = cell->bounding_box();
                    box.extend(abs_tol);
                    if (!box.point_inside(c))
                      continue;
                    Point<dim> ref;
                    try
                      {
                        ref = mapping.transform_real_to_unit_cell(cell, c);
                      }
                    catch (
                      const typename Mapping<dim>::ExcTransformationFailed &)
                      {
                        continue;
                      }
                    const double ref_tol =
                      abs_tol / cell->minimum_vertex_distance();
                    // Face f of the unit cell is x_{f/2} = f % 2.
                    if (GeometryInfo<dim>::is_inside_unit_cell(ref, ref_tol) &&
                        std::fabs(ref[f / 2] - f % 2) <= ref_tol)
                      {
                        on_face = true;
                        break;
                      }
                  }
            if (Utilities::MPI::max(static_cast<int>(on_face), comm) == 0)
              scene.fail("Surface load",
                         "Center",
                         where +
                           " (a point force) is not on a face of the "
                           "loaded Boundary id " +
                           std::to_string(load.boundary_id) +
                           " of the FEM mesh (tolerance " +
                           format_number(abs_tol) + ").");
            if (owner == rank)
              {
                xi = GeometryInfo<dim>::project_to_unit_cell(xi);
                found->get_dof_indices(indices);
                local = 0;
                for (unsigned int i = 0; i < n; ++i)
                  if (fe.system_to_component_index(i).first == vertical)
                    local[i] = -A * fe.shape_value(i, xi);
                constraints.distribute_local_to_global(local,
                                                       indices,
                                                       patch_load);
              }
          }
        patch_load.compress(VectorOperation::add);
      }

    // General tractions: quadrature data per face, the expression is
    // evaluated every step.
    if (scene.traction.boundary_ids.empty())
      return;
    traction = std::make_unique<FunctionParser<dim>>(dim);
    traction->initialize(dim == 2 ? "x,y,t" : "x,y,z,t",
                         split_list(scene.traction.expression, ';'),
                         expression_constants(),
                         true);
    const auto       &ids = scene.traction.boundary_ids;
    FEFaceValues<dim> fe_face(mapping,
                              fe,
                              QGauss<dim - 1>(degree + 1),
                              update_values | update_quadrature_points |
                                update_JxW_values);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const unsigned int f : cell->face_indices())
          if (cell->at_boundary(f) &&
              std::find(ids.begin(), ids.end(), cell->face(f)->boundary_id()) !=
                ids.end())
            {
              fe_face.reinit(cell, f);
              cell->get_dof_indices(indices);
              TractionFace       face;
              const unsigned int n_q = fe_face.n_quadrature_points;
              for (unsigned int q = 0; q < n_q; ++q)
                {
                  face.points.push_back(fe_face.quadrature_point(q));
                  face.JxW.push_back(fe_face.JxW(q));
                }
              for (unsigned int i = 0; i < n; ++i)
                {
                  face.dofs.push_back(partitioner.global_to_local(indices[i]));
                  face.comps.push_back(fe.system_to_component_index(i).first);
                  for (unsigned int q = 0; q < n_q; ++q)
                    face.shape.push_back(fe_face.shape_value(i, q));
                }
              traction_faces.push_back(std::move(face));
            }
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::setup_receivers()
  {
    // Precomputed point evaluation: the owning rank (the lowest whose owned
    // cells contain the point) keeps the cell's DoFs and shape values.
    using namespace dealii;
    const auto                          &partitioner = *u.get_partitioner();
    const unsigned int                   n           = fe.n_dofs_per_cell();
    std::vector<types::global_dof_index> indices(n);
    // The scene check's tolerance (simulation.cc), so that every receiver
    // it accepted is found.
    const double abs_tol = domain.tolerance();
    for (unsigned int r = 0; r < scene.receivers.points.size(); ++r)
      {
        Point<dim> p;
        for (unsigned int d = 0; d < dim; ++d)
          p[d] = scene.receivers.points[r][d];
        receiver_points.push_back(p);
        typename DoFHandler<dim>::active_cell_iterator found;
        Point<dim>                                     xi;
        const bool         have = find_owned_cell(dof_handler,
                                          mapping,
                                          p,
                                          1e-9,
                                          abs_tol,
                                          comm,
                                          found,
                                          xi);
        const unsigned int owner =
          Utilities::MPI::min(have ? rank : numbers::invalid_unsigned_int,
                              comm);
        if (owner == numbers::invalid_unsigned_int)
          scene.fail("Receivers",
                     "Points",
                     "receiver " + std::to_string(r) + " at " +
                       format_point(&p[0], dim) +
                       " lies in no cell of the FEM mesh (tolerance " +
                       format_number(abs_tol) + ").");
        Stencil stencil;
        if (owner == rank)
          {
            xi = GeometryInfo<dim>::project_to_unit_cell(xi);
            found->get_dof_indices(indices);
            for (unsigned int i = 0; i < n; ++i)
              {
                const double w = fe.shape_value(i, xi);
                if (w == 0.)
                  continue;
                stencil.dofs.push_back(partitioner.global_to_local(indices[i]));
                stencil.comps.push_back(fe.system_to_component_index(i).first);
                stencil.weights.push_back(w);
              }
          }
        stencils.push_back(std::move(stencil));
      }
    receivers = ReceiverSeries<dim>(receiver_points);
  }

  template <int dim>
  double
  FEMSolver<dim>::Impl::largest_eigenvalue()
  {
    // Lanczos on the symmetric H = M^-1/2 K M^-1/2 (same spectrum as
    // M^-1 K). The bound is the largest Ritz value plus its residual
    // |beta_k s_k|, which is >= the Ritz value and, once the top of the
    // spectrum is resolved, >= lambda_max. The start vector is a
    // pseudo-random function of the node position and component, so
    // that it does not depend on the DoF numbering (rank count).
    const unsigned int k = std::max(options.lanczos_steps, 2u);
    VectorType         q, q_old, w, tmp, scale;
    for (VectorType *vec : {&q, &q_old, &w, &tmp, &scale})
      op->initialize_dof_vector(*vec);
    const unsigned int n_owned = q.locally_owned_size();
    for (unsigned int i = 0; i < n_owned; ++i)
      {
        const auto  &x    = support_point[i];
        double       s    = 0.7 * component[i] + 0.1;
        const double c[3] = {12.9898, 78.233, 37.719};
        for (unsigned int d = 0; d < dim; ++d)
          s += c[d] * x[d];
        const double r         = std::sin(s) * 43758.5453;
        q.local_element(i)     = r - std::floor(r) - 0.5;
        scale.local_element(i) = std::sqrt(inv_mass.local_element(i));
      }
    q /= q.l2_norm();
    std::vector<double> alpha, beta;
    double              beta_old = 0;
    for (unsigned int j = 0; j < k; ++j)
      {
        for (unsigned int i = 0; i < n_owned; ++i)
          tmp.local_element(i) = q.local_element(i) * scale.local_element(i);
        op->vmult(w, tmp);
        for (unsigned int i = 0; i < n_owned; ++i)
          w.local_element(i) *= scale.local_element(i);
        const double a = w * q;
        w.add(-a, q, -beta_old, q_old);
        const double b = w.l2_norm();
        alpha.push_back(a);
        beta.push_back(b);
        if (b < 1e-12 * std::fabs(a))
          break;
        q_old = q;
        q.equ(1. / b, w);
        beta_old = b;
      }
    const unsigned int               m = alpha.size();
    dealii::LAPACKFullMatrix<double> T(m, m);
    double                           gershgorin = 0;
    for (unsigned int j = 0; j < m; ++j)
      {
        T(j, j) = alpha[j];
        if (j + 1 < m)
          T(j, j + 1) = T(j + 1, j) = beta[j];
        gershgorin =
          std::max(gershgorin,
                   std::fabs(alpha[j]) + beta[j] + (j > 0 ? beta[j - 1] : 0.));
      }
    dealii::Vector<double>     ritz;
    dealii::FullMatrix<double> vectors;
    T.compute_eigenvalues_symmetric(-2 * gershgorin - 1,
                                    2 * gershgorin + 1,
                                    0.,
                                    ritz,
                                    vectors);
    const unsigned int top      = ritz.size() - 1;
    const double       theta    = ritz[top];
    const double       residual = std::fabs(beta[m - 1] * vectors(m - 1, top));
    return theta + residual;
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::choose_time_step()
  {
    // The face springs of a damping layer stiffen the damped nodes
    // (explicit, like K): bound their share.
    lambda_max = largest_eigenvalue() +
                 dealii::Utilities::MPI::max(spring_eigenvalue_bound, comm);
    bound                   = 2. / std::sqrt(lambda_max);
    const auto  &t          = scene.time;
    const double pulse_step = scene.pulse_step_limit();
    if (t.time_step > 0)
      {
        if (t.time_step > bound && !t.force_time_step)
          scene.fail("Time",
                     "Time step",
                     format_number(t.time_step) +
                       " exceeds the FEM stability bound " +
                       format_number(bound) +
                       " (2 / sqrt(lambda_max(M^-1 K)), lambda_max = " +
                       format_number(lambda_max) +
                       "); use a smaller step, or set Force time step = true "
                       "to run anyway.");
        // Land exactly on the end time, as the SPH solver does: the given
        // step is shortened to End time / ceil(End time / Time step).
        n_steps = std::max(1UL,
                           static_cast<unsigned long>(
                             std::ceil(t.end_time / t.time_step - 1e-9)));
        dt      = t.end_time / n_steps;
      }
    else
      {
        n_steps = static_cast<unsigned long>(std::ceil(
          t.end_time / std::min(t.safety_factor * bound, pulse_step) - 1e-9));
        dt      = t.end_time / n_steps;
      }
    summary.lambda_max      = lambda_max;
    summary.stability_bound = bound;
    summary.time_step       = dt;
    summary.n_steps         = n_steps;
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::assemble_traction(const double t)
  {
    traction_load = 0;
    traction->set_time(t);
    dealii::Vector<double> value(dim);
    std::vector<double>    T;
    double                 bad = std::numeric_limits<double>::infinity();
    dealii::Point<dim>     where;
    for (const auto &face : traction_faces)
      {
        const unsigned int n_q = face.points.size();
        T.resize(n_q * dim);
        for (unsigned int q = 0; q < n_q; ++q)
          {
            traction->vector_value(face.points[q], value);
            for (unsigned int d = 0; d < dim; ++d)
              T[q * dim + d] = value[d] * face.JxW[q];
            if (!std::all_of(value.begin(),
                             value.end(),
                             [](const double x) { return std::isfinite(x); }) &&
                !std::isfinite(bad))
              {
                bad   = t;
                where = face.points[q];
              }
          }
        for (unsigned int i = 0; i < face.dofs.size(); ++i)
          {
            double sum = 0;
            for (unsigned int q = 0; q < n_q; ++q)
              sum += T[q * dim + face.comps[i]] * face.shape[i * n_q + q];
            traction_load.local_element(face.dofs[i]) += sum;
          }
      }
    traction_load.compress(dealii::VectorOperation::add);
    // Collective, as every rank assembles: a traction that turns
    // non-finite (1 / (t - 0.5)) stops the run naming the entry, not as an
    // energy blow-up of unknown cause.
    check_finite(bad,
                 where,
                 "Traction",
                 "Expression",
                 scene.traction.expression,
                 "a quadrature point of a Traction face");
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::evaluate_receivers(const VectorType    &vector,
                                           std::vector<double> &out) const
  {
    out.assign(stencils.size() * dim, 0.);
    for (unsigned int r = 0; r < stencils.size(); ++r)
      {
        const auto &s = stencils[r];
        for (unsigned int j = 0; j < s.dofs.size(); ++j)
          out[r * dim + s.comps[j]] +=
            s.weights[j] * vector.local_element(s.dofs[j]);
      }
  }

  template <int dim>
  dealii::Tensor<1, dim>
  FEMSolver<dim>::Impl::total_load(const double t)
  {
    const double s = has_patch ? history->value(t) : 0.;
    if (traction)
      assemble_traction(t);
    std::array<double, dim> sum{};
    for (unsigned int i = 0; i < u.locally_owned_size(); ++i)
      sum[component[i]] += s * patch_load.local_element(i) +
                           (traction ? traction_load.local_element(i) : 0.);
    dealii::Tensor<1, dim> total;
    for (unsigned int d = 0; d < dim; ++d)
      total[d] = dealii::Utilities::MPI::sum(sum[d], comm);
    return total;
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::write_snapshot(const VectorType &velocity,
                                       const double      t)
  {
    using namespace dealii;
    DataOut<dim> data_out;
    data_out.attach_dof_handler(dof_handler);
    const std::vector<DataComponentInterpretation::DataComponentInterpretation>
      vector_field(dim,
                   DataComponentInterpretation::component_is_part_of_vector);
    data_out.add_data_vector(u,
                             std::vector<std::string>(dim, "displacement"),
                             DataOut<dim>::type_dof_data,
                             vector_field);
    data_out.add_data_vector(velocity,
                             std::vector<std::string>(dim, "velocity"),
                             DataOut<dim>::type_dof_data,
                             vector_field);
    data_out.build_patches(mapping, degree);
    std::exception_ptr error;
    try
      {
        const std::string name =
          data_out.write_vtu_with_pvtu_record(output_dir + "/",
                                              "solution",
                                              snapshots.size(),
                                              comm,
                                              4);
        snapshots.emplace_back(t, name);
      }
    catch (...)
      {
        error = std::current_exception();
      }
    if (rank == 0 && !error)
      try
        {
          const std::string path = output_dir + "/solution.pvd";
          std::ofstream     pvd(path);
          DataOutBase::write_pvd_record(pvd, snapshots);
          close_checked(pvd, path);
        }
      catch (...)
        {
          error = std::current_exception();
        }
    // Covers the .pvd and errors thrown before deal.II's collective VTU
    // writing; a rank failing inside that writer leaves the others in it.
    agree(comm, error);
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::fail_unstable(const unsigned long step,
                                      const double        t,
                                      const double        energy)
  {
    // Where: the node with the largest |u| (NaN counts as largest).
    struct
    {
      double value;
      int    rank;
    } local{-1., static_cast<int>(rank)}, global;
    unsigned int where = 0;
    for (unsigned int i = 0; i < u.locally_owned_size(); ++i)
      {
        const double a = std::isfinite(u.local_element(i))
                           ? std::fabs(u.local_element(i))
                           : std::numeric_limits<double>::max();
        if (a > local.value)
          {
            local.value = a;
            where       = i;
          }
      }
    MPI_Allreduce(&local, &global, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm);
    double x[3] = {0, 0, 0};
    if (static_cast<int>(rank) == global.rank && !support_point.empty())
      for (unsigned int d = 0; d < dim; ++d)
        x[d] = support_point[where][d];
    MPI_Bcast(x, 3, MPI_DOUBLE, global.rank, comm);
    if (rank == 0 && options.write_output)
      energies.write_csv(output_dir + "/energy.csv");
    std::ostringstream msg;
    msg << "FEM run unstable at step " << step << ", t = " << t << ": energy "
        << energy
        << " (NaN or more than 1000 times the energy put in); largest "
           "displacement at "
        << format_point(x, dim) << ". The time step " << dt
        << " vs. the stability bound " << bound
        << (dt > bound ? " (above it: Force time step)" : "") << ".";
    throw InstabilityError(msg.str());
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::check_finite(const double              t,
                                     const dealii::Point<dim> &x,
                                     const std::string        &subsection,
                                     const std::string        &entry,
                                     const std::string        &expression,
                                     const std::string        &context) const
  {
    struct
    {
      double value;
      int    rank;
    } local{t, static_cast<int>(rank)}, global;
    MPI_Allreduce(&local, &global, 1, MPI_DOUBLE_INT, MPI_MINLOC, comm);
    if (!std::isfinite(global.value))
      return;
    dealii::Point<dim> where = x; // the point of the rank that found it
    MPI_Bcast(&where[0], dim, MPI_DOUBLE, global.rank, comm);
    scene.fail(subsection,
               entry,
               "'" + expression +
                 "' is not finite at t = " + format_number(global.value) +
                 ", x = " + format_point(&where[0], dim) + " (" + context +
                 ").");
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::run(std::ostream &log)
  {
    using namespace dealii;
    ConditionalOStream out(log, rank == 0);
    Timer              output_timer, op_timer;
    output_timer.stop();
    op_timer.stop();
    Timer loop_timer;

    if (options.write_output)
      {
        output_dir = scene.output.directory + "/fem";
        // agree() also stands for the barrier: the others write there next.
        std::exception_ptr error;
        if (rank == 0)
          try
            {
              std::filesystem::create_directories(output_dir);
            }
          catch (...)
            {
              error = std::current_exception();
            }
        agree(comm, error);
      }

    const unsigned int  n_owned = u.locally_owned_size();
    double *const       up      = u.begin();
    double *const       vp      = v.begin();
    const double *const kup     = ku.begin();
    const double *const mp      = mass.begin();
    const double *const imp     = inv_mass.begin();
    const double *const pp      = patch_load.begin();
    const double *const tp      = traction_load.begin();
    const double        half_dt = 0.5 * dt;

    const auto load_scale = [&](const double t) {
      return has_patch ? history->value(t) : 0.;
    };
    const auto fixed_value = [&](const unsigned int i, const double t) {
      fixed_displacement->set_time(t);
      return fixed_displacement->value(support_point[i], component[i]);
    };

    // Initial state: u^0 and v^{-1/2} = v^0 - dt/2 M^-1 (F^0 - K u^0 - C v^0),
    // the layer's face springs included in K, C the dashpots.
    u = 0;
    v = 0;
    for (unsigned int i = 0; i < n_owned; ++i)
      {
        if (initial_displacement)
          up[i] = initial_displacement(support_point[i], component[i]);
        if (initial_velocity)
          vp[i] = initial_velocity(support_point[i], component[i]);
      }
    for (const unsigned int i : dirichlet_dofs)
      up[i] = fixed_value(i, 0.);
    u.update_ghost_values();
    op->vmult(ku, u);
    if (traction)
      assemble_traction(0.);
    {
      // The dashpots read v^0, before the loop below changes it.
      for (const auto &node : damped_nodes)
        {
          Tensor<1, dim> v0, x0;
          for (unsigned int a = 0; a < dim; ++a)
            {
              v0[a] = vp[node.dofs[a]];
              x0[a] = up[node.dofs[a]];
            }
          const Tensor<1, dim> f = node.spring * x0 + node.damping * v0;
          for (unsigned int a = 0; a < dim; ++a)
            vp[node.dofs[a]] += half_dt / node.mass * f[a];
        }
      const double s = load_scale(0.);
      for (unsigned int i = 0; i < n_owned; ++i)
        vp[i] -=
          half_dt * imp[i] * (s * pp[i] + (traction ? tp[i] : 0.) - kup[i]);
      // v^{-1/2} = (g(0) - g(-dt)) / dt, as SPH starts; where g(-dt) does
      // not exist (sqrt(t)) the one-sided u^{-1} = 2 g(0) - g(dt).
      for (const unsigned int i : dirichlet_dofs)
        {
          const double back = fixed_value(i, -dt);
          vp[i]             = std::isfinite(back) ? (up[i] - back) / dt
                                                  : (fixed_value(i, dt) - up[i]) / dt;
        }
    }

    // Damped nodes: (M + dt/2 C)^-1.
    for (auto &node : damped_nodes)
      {
        Tensor<2, dim> A = (0.5 * dt) * node.damping;
        for (unsigned int a = 0; a < dim; ++a)
          A[a][a] += node.mass;
        node.inverse = invert(A);
      }

    // Receiver samples at the first step at or after each k * interval
    // (every step for interval 0), at that step's own time, as SPH does:
    // the error measures resample traces to their times by cubic
    // interpolation, where a linear interpolation here between steps
    // would add an O(dt^2) error of its own to the FEM traces.
    const double        interval = scene.receivers.interval;
    const unsigned long n_samples =
      interval > 0 ? static_cast<unsigned long>(
                       std::floor(scene.time.end_time / interval + 1e-9)) +
                       1
                   : n_steps + 1;
    const auto sample_time = [&](const unsigned long k) {
      return interval > 0 ? k * interval : k * dt;
    };
    const unsigned int  n_rec = stencils.size();
    std::vector<double> samples;
    samples.reserve(n_samples * n_rec * 2 * dim);
    std::vector<double> sample_t;
    unsigned long       next_sample = 0;
    // Receiver displacement at steps n-1, n, n+1 and velocity at n:
    // v_r^n = (u_r^{n+1} - u_r^{n-1}) / (2 dt), exactly the average of the
    // half-step velocities, without a ghost exchange of v.
    std::vector<double> ur_prev, ur_cur, ur_next, vr_cur, tmp;
    evaluate_receivers(u, ur_cur);
    {
      VectorType u_old(u);
      u_old.add(-dt, v);
      u_old.update_ghost_values();
      evaluate_receivers(u_old, ur_prev);
    }

    const unsigned int energy_interval = scene.output.energy_interval;
    const unsigned int check_interval =
      energy_interval > 0 ? std::min(energy_interval, 10u) : 10u;
    double work = 0, absorbed = 0; // local, cumulative
    double work_start = 0, absorbed_start = 0;
    // Instability: energy above 1000 (E0 + max |load work|).
    double              initial_energy = 0, max_work = 0;
    double              snapshot_next     = 0;
    const double        snapshot_interval = scene.output.snapshot_interval;
    VectorType          v_save, v_bar;
    std::vector<double> surface_v_old;
    unsigned long       progress_every = 0;
    double              t_loop_start   = 0;
    // The earliest time with a non-finite Fixed displacement, and where.
    double     fixed_bad = std::numeric_limits<double>::infinity();
    Point<dim> fixed_bad_point;

    setup_surface();
    out << "FEM: Q" << degree << " " << op->name() << ", " << summary.n_cells
        << " cells, " << summary.n_dofs << " DoFs, dt " << dt << " (bound "
        << bound << "), " << n_steps << " steps\n";

    for (unsigned long n = 0; n <= n_steps; ++n)
      {
        const double t      = n * dt;
        time                = t;
        const bool snapshot = options.write_output && snapshot_interval > 0 &&
                              t >= snapshot_next - 1e-9 * dt;
        const bool energy_row =
          energy_interval > 0 && (n % energy_interval == 0 || n == n_steps);
        const bool check = energy_row || n % check_interval == 0 ||
                           n == n_steps ||
                           (progress_every > 0 && n % progress_every == 0);
        if (snapshot)
          {
            v_save.reinit(v, true);
            v_save = v;
          }

        if (n > 0)
          {
            op_timer.start();
            op->vmult(ku, u);
            op_timer.stop();
          }
        if (traction)
          assemble_traction(t);
        const double s = load_scale(t);

        // Surface samples due in [t_n, t_n+1) need v^{n-1/2} there.
        const auto surface_due = [&](const double T) {
          return T >= t - 1e-9 * dt &&
                 (T < t + dt - 1e-9 * dt || n == n_steps) &&
                 std::find(surface.times.begin(), surface.times.end(), T) ==
                   surface.times.end();
        };
        const bool surface_step =
          std::any_of(scene.receivers.surface_times.begin(),
                      scene.receivers.surface_times.end(),
                      surface_due);
        if (surface_step)
          {
            surface_v_old.resize(surface_dofs.size());
            for (unsigned int k = 0; k < surface_dofs.size(); ++k)
              surface_v_old[k] = vp[surface_dofs[k]];
          }

        // Energies at t_n (see doc/fem.md): kinetic is the leap-frog one,
        // 1/2 v^{n+1/2} M v^{n-1/2}, strain 1/2 u^n K u^n; the work sums
        // dt F^m v^m (v^m the mean of the half steps) need the end terms
        // -dt/2 F^n v^{n+1/2} (and the same at m = 0) to close the balance
        // exactly. The instability check uses 1/2 |v^m|_M^2 instead, which
        // is >= 0.
        double kinetic = 0, mean_kinetic = 0, strain = 0, work_end = 0,
               absorbed_end = 0;
        for (unsigned int i = 0; i < n_owned; ++i)
          {
            if (kind[i] != regular)
              continue;
            const double f    = s * pp[i] + (traction ? tp[i] : 0.);
            const double vold = vp[i];
            const double vnew = vold + dt * imp[i] * (f - kup[i]);
            const double vbar = 0.5 * (vold + vnew);
            work += dt * f * vbar;
            if (check || n == 0)
              {
                kinetic += 0.5 * mp[i] * vold * vnew;
                mean_kinetic += 0.5 * mp[i] * vbar * vbar;
                strain += 0.5 * up[i] * kup[i];
                work_end += half_dt * f * vnew;
                if (n == 0)
                  work_start += half_dt * f * vold;
              }
            vp[i] = vnew;
          }
        for (const auto &node : damped_nodes)
          {
            Tensor<1, dim> vold, f, rhs, un;
            for (unsigned int a = 0; a < dim; ++a)
              {
                const unsigned int i = node.dofs[a];
                vold[a]              = vp[i];
                un[a]                = up[i];
                f[a]                 = s * pp[i] + (traction ? tp[i] : 0.);
                rhs[a] = node.mass * vold[a] + dt * (f[a] - kup[i]);
              }
            rhs -= (0.5 * dt) * (node.damping * vold);
            // The layer's face spring, explicit like K u (zero elsewhere).
            const Tensor<1, dim> su = node.spring * un;
            rhs -= dt * su;
            const Tensor<1, dim> vnew  = node.inverse * rhs;
            const Tensor<1, dim> vbar  = 0.5 * (vold + vnew);
            const Tensor<1, dim> cvbar = node.damping * vbar;
            work += dt * (f * vbar);
            absorbed += dt * (vbar * cvbar);
            for (unsigned int a = 0; a < dim; ++a)
              {
                const unsigned int i = node.dofs[a];
                vp[i]                = vnew[a];
                if (check || n == 0)
                  strain += 0.5 * up[i] * kup[i];
              }
            if (check || n == 0)
              {
                kinetic += 0.5 * node.mass * (vold * vnew);
                mean_kinetic += 0.5 * node.mass * (vbar * vbar);
                strain += 0.5 * (un * su);
                work_end += half_dt * (f * vnew);
                absorbed_end += half_dt * (vnew * cvbar);
                if (n == 0)
                  {
                    work_start += half_dt * (f * vold);
                    absorbed_start += half_dt * (vold * cvbar);
                  }
              }
          }
        for (const unsigned int i : dirichlet_dofs)
          {
            const double vold = vp[i];
            const double g    = fixed_value(i, t + dt);
            if (!std::isfinite(g) && t + dt < fixed_bad)
              {
                fixed_bad       = t + dt;
                fixed_bad_point = support_point[i];
              }
            const double vnew = (g - up[i]) / dt;
            const double vbar = 0.5 * (vold + vnew);
            // Loads plus the reaction of the prescribed motion: M a + K u.
            const double f = mp[i] * (vnew - vold) / dt + kup[i];
            work += dt * f * vbar;
            if (check || n == 0)
              {
                kinetic += 0.5 * mp[i] * vold * vnew;
                mean_kinetic += 0.5 * mp[i] * vbar * vbar;
                strain += 0.5 * up[i] * kup[i];
                work_end += half_dt * f * vnew;
                if (n == 0)
                  work_start += half_dt * f * vold;
              }
            vp[i] = vnew;
          }
        if (check)
          {
            const std::vector<double> local{kinetic,
                                            strain,
                                            work - work_start - work_end,
                                            absorbed - absorbed_start -
                                              absorbed_end,
                                            mean_kinetic,
                                            work_end,
                                            std::isfinite(fixed_bad) ? 1. : 0.,
                                            // Asked to stop: every rank
                                            // stops at the same step.
                                            double(stop_requested())};
            std::vector<double>       global(local.size());
            Utilities::MPI::sum(local, comm, global);
            // A non-finite Fixed displacement is the scene's fault, not an
            // instability: say so before the energy check sees the NaN.
            if (global[6] > 0)
              check_fixed_finite(fixed_bad, fixed_bad_point);
            if (global[7] > 0)
              throw_interrupted(stop_requested() != 0 ? stop_requested()
                                                      : SIGTERM,
                                "FEM",
                                n,
                                t);
            const double energy = global[4] + global[1];
            if (n == 0)
              initial_energy = energy;
            // The energy of level n holds the mean of v^{n -+ 1/2}, i.e.
            // the load's half step after t_n: with a load that starts
            // smoothly (F(0) = 0) the work up to t_n is zero at step 1 while
            // that energy is not, and a check there stopped healthy runs.
            // The scale also takes the work with that half step.
            max_work = std::max({max_work,
                                 std::fabs(global[2]),
                                 std::fabs(global[2] + global[5])});
            if (energy_row)
              energies.add({n, t, global[0], global[1], global[2], global[3]});
            if (!std::isfinite(energy) ||
                (energy > 1e3 * (initial_energy + max_work) && energy > 0))
              fail_unstable(n, t, energy);
            if (progress_every > 0 && n % progress_every == 0 && n > 0)
              {
                const double elapsed = loop_timer.wall_time() - t_loop_start;
                const double eta     = elapsed / n * (n_steps - n);
                std::ostringstream line;
                line << "  FEM step " << n << "/" << n_steps
                     << ", t = " << std::setprecision(4) << t << " ("
                     << std::setprecision(3) << 100. * n / n_steps << "%), ETA "
                     << format_seconds(eta) << ", energy "
                     << std::setprecision(4) << energy << "\n";
                out << line.str();
              }
          }

        if (snapshot)
          {
            output_timer.start();
            v_bar.reinit(v, true);
            v_bar.equ(0.5, v_save);
            v_bar.add(0.5, v);
            v_bar.update_ghost_values();
            write_snapshot(v_bar, t);
            snapshot_next += snapshot_interval;
            output_timer.stop();
          }

        // Surface samples for T in [t_n, t_n+1), third order as SPH's:
        // u^n + tau v^n + tau^2/2 a^n, v^n the mean of the half steps and
        // a^n their difference over dt (u^n + tau v^{n+1/2} alone is
        // the linear interpolation between the steps, O(dt^2)).
        if (surface_step)
          for (const double T : scene.receivers.surface_times)
            if (surface_due(T))
              {
                surface.times.push_back(T);
                const double tau = T - t;
                for (unsigned int k = 0; k < surface_dofs.size(); ++k)
                  {
                    const unsigned int i  = surface_dofs[k];
                    const double       vo = surface_v_old[k], vn = vp[i];
                    surface.values.push_back(up[i] + tau * 0.5 * (vo + vn) +
                                             0.5 * tau * tau * (vn - vo) / dt);
                  }
              }

        // u^{n+1} (not at the last step: the run ends with u^N, t_N).
        if (n < n_steps)
          {
            for (unsigned int i = 0; i < n_owned; ++i)
              up[i] += dt * vp[i];
            for (const unsigned int i : dirichlet_dofs)
              up[i] = fixed_value(i, t + dt);
            u.update_ghost_values();
            evaluate_receivers(u, ur_next);
          }
        else
          {
            // u_r^{N+1} = u_r^N + dt v_r^{N+1/2}, for v_r^N.
            v.update_ghost_values();
            evaluate_receivers(v, tmp);
            v.zero_out_ghost_values();
            ur_next = ur_cur;
            for (unsigned int j = 0; j < tmp.size(); ++j)
              ur_next[j] += dt * tmp[j];
          }
        vr_cur.resize(ur_cur.size());
        for (unsigned int j = 0; j < ur_cur.size(); ++j)
          vr_cur[j] = (ur_next[j] - ur_prev[j]) / (2 * dt);
        if (next_sample < n_samples &&
            sample_time(next_sample) <= t + 1e-9 * dt)
          {
            samples.insert(samples.end(), ur_cur.begin(), ur_cur.end());
            samples.insert(samples.end(), vr_cur.begin(), vr_cur.end());
            sample_t.push_back(t);
            while (next_sample < n_samples &&
                   sample_time(next_sample) <= t + 1e-9 * dt)
              ++next_sample;
          }
        ur_prev.swap(ur_cur);
        ur_cur.swap(ur_next);

        // After a few steps: how often to print progress (every ~5 s on
        // runs that take more than ~5 s), decided on rank 0's clock.
        if (n == 0)
          t_loop_start = loop_timer.wall_time();
        if (n == 10 && n_steps > 20)
          {
            const double per_step =
              (loop_timer.wall_time() - t_loop_start) / 10.;
            unsigned long every = 0;
            if (per_step * n_steps > 5.)
              every = std::max<unsigned long>(1,
                                              static_cast<unsigned long>(
                                                5. / per_step));
            progress_every = Utilities::MPI::broadcast(comm, every, 0);
          }
      }
    // The loop ends with u^N (time t_N) and v^{N+1/2}.

    // Samples: owners hold values, others zeros; sum them everywhere.
    Utilities::MPI::sum(samples, comm, samples);
    std::vector<Tensor<1, dim>> us(n_rec), vs(n_rec);
    for (unsigned int k = 0; k < sample_t.size(); ++k)
      {
        const double *block = samples.data() + k * 2 * n_rec * dim;
        for (unsigned int r = 0; r < n_rec; ++r)
          for (unsigned int d = 0; d < dim; ++d)
            {
              us[r][d] = block[r * dim + d];
              vs[r][d] = block[n_rec * dim + r * dim + d];
            }
        receivers.add_sample(sample_t[k], us, vs);
      }
    summary.operator_seconds = Utilities::MPI::max(op_timer.wall_time(), comm);
    output_timer.start();
    gather_surface();
    {
      // The timings below are collective: a failed write on rank 0 must
      // stop the others too.
      std::exception_ptr error;
      if (options.write_output && rank == 0)
        try
          {
            if (!surface.empty())
              surface.write_csv(output_dir + "/surface.csv");
            receivers.write_csv(output_dir + "/receivers.csv");
            receivers.write_hdf5(output_dir + "/receivers.h5");
            if (energy_interval > 0)
              energies.write_csv(output_dir + "/energy.csv");
          }
        catch (...)
          {
            error = std::current_exception();
          }
      agree(comm, error);
    }
    output_timer.stop();
    summary.output_seconds =
      Utilities::MPI::max(output_timer.wall_time(), comm);
    summary.stepping_seconds =
      Utilities::MPI::max(loop_timer.wall_time(), comm) -
      summary.output_seconds;
    summary.final_time           = n_steps * dt;
    summary.dof_steps_per_second = summary.n_dofs *
                                   static_cast<double>(n_steps) /
                                   std::max(summary.stepping_seconds, 1e-9);
    if (rank == 0)
      summary.print(log);
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::setup_surface()
  {
    using namespace dealii;
    surface            = SurfaceSamples<dim>();
    surface.resolution = summary.cell_size / degree;
    surface_dofs.clear();
    if (scene.receivers.surface_times.empty())
      return;
    const auto                          &partitioner = *u.get_partitioner();
    std::vector<types::global_dof_index> face_dofs(fe.n_dofs_per_face());
    std::vector<bool>                    seen(u.locally_owned_size(), false);
    // Ghost cells too, as for the Fixed faces in setup_boundaries(); after
    // the owned ones, which keeps the order of the points found before.
    for (const bool owned : {true, false})
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (!cell->is_artificial() && cell->is_locally_owned() == owned)
          for (const auto &face : cell->face_iterators())
            if (face->at_boundary() &&
                scene.boundary.kind(face->boundary_id()) == BoundaryKind::free)
              {
                face->get_dof_indices(face_dofs);
                for (const auto g : face_dofs)
                  if (partitioner.in_local_range(g))
                    {
                      const unsigned int i = partitioner.global_to_local(g);
                      if (component[i] == dim - 1 && !seen[i])
                        {
                          seen[i] = true;
                          surface_dofs.push_back(i);
                          surface.points.push_back(support_point[i]);
                        }
                    }
              }
  }

  template <int dim>
  void
  FEMSolver<dim>::Impl::gather_surface()
  {
    using namespace dealii;
    if (scene.receivers.surface_times.empty() || n_ranks == 1)
      return;
    // Rank 0 gets every rank's points and, time by time, their values.
    std::vector<double> coords;
    for (const auto &p : surface.points)
      for (unsigned int d = 0; d < dim; ++d)
        coords.push_back(p[d]);
    const auto all_coords = Utilities::MPI::gather(comm, coords, 0);
    const auto all_values = Utilities::MPI::gather(comm, surface.values, 0);
    if (rank != 0)
      return;
    const std::size_t   nt = surface.times.size();
    SurfaceSamples<dim> merged;
    merged.times      = surface.times;
    merged.resolution = surface.resolution;
    std::vector<std::size_t> offset;
    for (const auto &c : all_coords)
      {
        offset.push_back(merged.points.size());
        for (std::size_t j = 0; j < c.size(); j += dim)
          {
            Point<dim> p;
            for (unsigned int d = 0; d < dim; ++d)
              p[d] = c[j + d];
            merged.points.push_back(p);
          }
      }
    const std::size_t np = merged.points.size();
    merged.values.assign(nt * np, 0.);
    for (std::size_t r = 0; r < all_values.size(); ++r)
      {
        const std::size_t nr = all_coords[r].size() / dim;
        for (std::size_t k = 0; k < nt; ++k)
          for (std::size_t j = 0; j < nr; ++j)
            merged.values[k * np + offset[r] + j] = all_values[r][k * nr + j];
      }
    surface = std::move(merged);
  }

  template <int dim>
  double
  FEMSolver<dim>::Impl::l2_error(const Field &exact) const
  {
    using namespace dealii;
    const FieldFunction<dim> function(exact);
    Vector<float>            cellwise(tria.n_active_cells());
    VectorTools::integrate_difference(mapping,
                                      dof_handler,
                                      u,
                                      function,
                                      cellwise,
                                      QGauss<dim>(degree + 2),
                                      VectorTools::L2_norm);
    return VectorTools::compute_global_error(tria,
                                             cellwise,
                                             VectorTools::L2_norm);
  }

  template <int dim>
  FEMSolver<dim>::FEMSolver(const Scene       &scene,
                            const Domain<dim> &domain,
                            const FEMOptions  &options)
    : impl(std::make_unique<Impl>(scene, domain, options))
  {}

  template <int dim>
  FEMSolver<dim>::~FEMSolver() = default;

  template <int dim>
  void
  FEMSolver<dim>::set_initial_condition(const Field &displacement,
                                        const Field &velocity)
  {
    impl->initial_displacement = displacement;
    impl->initial_velocity     = velocity;
  }

  template <int dim>
  void
  FEMSolver<dim>::run(std::ostream &log)
  {
    impl->run(log);
  }

  template <int dim>
  const SurfaceSamples<dim> &
  FEMSolver<dim>::surface_samples() const
  {
    return impl->surface;
  }

  template <int dim>
  const ReceiverSeries<dim> &
  FEMSolver<dim>::receivers() const
  {
    return impl->receivers;
  }

  template <int dim>
  const EnergySeries &
  FEMSolver<dim>::energies() const
  {
    return impl->energies;
  }

  template <int dim>
  const FEMSummary &
  FEMSolver<dim>::summary() const
  {
    return impl->summary;
  }

  template <int dim>
  double
  FEMSolver<dim>::time_step() const
  {
    return impl->dt;
  }

  template <int dim>
  double
  FEMSolver<dim>::current_time() const
  {
    return impl->time;
  }

  template <int dim>
  double
  FEMSolver<dim>::displacement_l2_error(const Field &exact) const
  {
    return impl->l2_error(exact);
  }

  template <int dim>
  dealii::Tensor<1, dim>
  FEMSolver<dim>::total_load(const double t) const
  {
    return impl->total_load(t);
  }

  template <int dim>
  void
  FEMSolver<dim>::apply_operator()
  {
    // ku is overwritten at the start of every step of run(), so using it
    // here leaves the time loop unchanged.
    impl->op->vmult(impl->ku, impl->u);
  }

  template <int dim>
  std::size_t
  FEMSolver<dim>::operator_memory() const
  {
    return impl->op->memory_consumption();
  }

  template class FEMSolver<2>;
  template class FEMSolver<3>;
} // namespace elastosph
