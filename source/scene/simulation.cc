#include <elastosph/analysis/lamb_reference.h>
#include <elastosph/analysis/stability_guard.h>
#include <elastosph/analysis/surface_error.h>
#include <elastosph/analytic/lamb_3d.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/base/stop_signal.h>
#include <elastosph/base/text.h>
#include <elastosph/boundary/damping_layer.h>
#include <elastosph/fem/fem_solver.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/scene/simulation.h>
#include <elastosph/sph/kernel.h>
#include <elastosph/sph/neighbor_list.h>
#include <elastosph/sph/sbp_derivative.h>
#include <elastosph/sph/sph_solver.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <memory>
#include <ostream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace elastosph
{
  template <int dim>
  Simulation<dim>::Simulation(const Scene &scene)
    : scene(scene)
  {}

  template <int dim>
  Simulation<dim>::~Simulation() = default;

  namespace
  {
    template <int dim>
    std::string
    format_point(const dealii::Point<dim> &p)
    {
      return elastosph::format_point(&p[0], dim);
    }

    // Checks that need the geometry: ids exist, receivers and the load lie
    // in the domain.
    template <int dim>
    void
    check_against_domain(const Scene &scene, const Domain<dim> &domain)
    {
      const auto &areas = domain.boundary_areas();
      std::string ids;
      for (const auto &a : areas)
        ids += (ids.empty() ? "" : ", ") + std::to_string(a.first);
      const auto check_ids = [&](const std::vector<unsigned int> &list,
                                 const std::string               &section,
                                 const std::string               &entry) {
        for (const auto id : list)
          if (areas.count(id) == 0)
            scene.fail(section,
                       entry,
                       "boundary id " + std::to_string(id) +
                         " does not exist; the geometry has ids " + ids +
                         (section == "Surface load" ? " (-1: no surface load)."
                                                    : "."));
      };
      check_ids(scene.boundary.free_ids, "Boundary conditions", "Free");
      check_ids(scene.boundary.fixed_ids, "Boundary conditions", "Fixed");
      check_ids(scene.boundary.transmitting_ids,
                "Boundary conditions",
                "Transmitting");
      check_ids(scene.traction.boundary_ids, "Traction", "Boundary ids");
      if (scene.surface_load.active())
        {
          check_ids({static_cast<unsigned int>(scene.surface_load.boundary_id)},
                    "Surface load",
                    "Boundary id");
          dealii::Point<dim> c;
          for (unsigned int d = 0; d < dim; ++d)
            c[d] = scene.surface_load.center[d];
          const double tol = domain.tolerance();
          if (!domain.contains(c, tol))
            scene.fail("Surface load",
                       "Center",
                       format_point(c) + " lies outside the domain.");
          // A box's face id 2 d (+ 1) is its lower (upper) face normal to
          // axis d: the centre must lie on it (the load ignores the normal
          // coordinate, so a centre off the face would be moved silently).
          const unsigned int id = scene.surface_load.boundary_id;
          if (domain.is_box() && id < 2 * dim)
            {
              const unsigned int d = id / 2;
              const double       plane =
                id % 2 ? domain.upper()[d] : domain.lower()[d];
              if (std::abs(c[d] - plane) > tol)
                scene.fail("Surface load",
                           "Center",
                           format_point(c) +
                             " is not on the loaded face (Boundary id " +
                             std::to_string(id) + ", the plane " +
                             std::string(1, "xyz"[d]) + " = " +
                             format_number(plane) +
                             "); a scene without a surface load sets "
                             "Surface load/Boundary id = -1.");
            }
        }
      for (unsigned int r = 0; r < scene.receivers.points.size(); ++r)
        {
          dealii::Point<dim> p;
          for (unsigned int d = 0; d < dim; ++d)
            p[d] = scene.receivers.points[r][d];
          const double tol = domain.tolerance();
          if (!domain.contains(p, tol))
            scene.fail(
              "Receivers",
              "Points",
              "receiver " + std::to_string(r) + " at " + format_point(p) +
                (domain.is_box()
                   ? " lies outside the domain, the box " +
                       format_point(domain.lower()) + " to " +
                       format_point(domain.upper()) + "."
                   : " lies outside the domain, the mesh (its bounding box is " +
                       format_point(domain.lower()) + " to " +
                       format_point(domain.upper()) + ")."));
          // The exact solution of a point force is singular at the force.
          if (scene.surface_load.active() &&
              scene.surface_load.half_width == 0 &&
              lamb_reference_applies(scene) && on_lamb_surface(scene, r))
            {
              double r2 = 0;
              for (unsigned int d = 0; d + 1 < dim; ++d)
                r2 += std::pow(p[d] - scene.surface_load.center[d], 2);
              if (std::sqrt(r2) <= tol)
                scene.fail("Receivers",
                           "Points",
                           "receiver " + std::to_string(r) + " at " +
                             format_point(p) +
                             " coincides with the point force (Surface "
                             "load/Half width = 0), where the exact solution "
                             "the errors are measured against is singular; "
                             "move it off the load or give the load a width.");
            }
        }
    }

    // The Rayleigh wavelength of the load's pulse, c_R T (the Ricker's
    // peak period is T / 2): the shortest wave it sends sets the error.
    double
    pulse_wavelength(const Scene &scene)
    {
      const bool ricker = scene.surface_load.time_function == "ricker";
      return analytic::rayleigh_speed(lamb_material(scene)) *
             scene.surface_load.pulse_duration / (ricker ? 2 : 1);
    }

    std::string
    output_directory(const Scene &scene)
    {
      return scene.output.directory.empty() ? std::string(".")
                                            : scene.output.directory;
    }

    // What a run of @p scene writes into its output directory, relative to
    // it: the results it replaces there.
    std::vector<std::string>
    result_paths(const Scene &scene)
    {
      std::vector<std::string> paths = {"errors.csv",
                                        "surface_errors.csv",
                                        "comparison.png",
                                        "summary.json",
                                        "analytic/receivers.csv"};
      if (scene.run_sph)
        paths.emplace_back("sph");
      if (scene.run_fem)
        paths.emplace_back("fem");
      return paths;
    }

    // The earlier results a run replaces wait in this folder of the output
    // directory until the run has written its own, so that a run that fails
    // (or is killed) gives them back. The file `replaced` there lists each
    // path the run writes as "moved <path>" (an earlier result was there)
    // or "new <path>", written before anything moves, and removed first
    // when a successful run clears the folder; restoring works path by path
    // and may be cut off and redone at any point without losing either.
    const std::string previous_results = ".elastosph_previous";

    struct Restored
    {
      bool any      = false; ///< earlier results were put back
      bool complete = true;  ///< all of them (else they stay in the folder)
    };

    // The earlier results go (after a successful run, or once they are
    // back), the list first, so that a clearing cut off is not taken for a
    // run to undo.
    void
    discard_previous_results(const std::string &dir)
    {
      namespace fs        = std::filesystem;
      const fs::path  put = fs::path(dir) / previous_results;
      std::error_code ec;
      fs::remove(put / "replaced", ec);
      fs::remove_all(put, ec);
    }

    // Remove what the run that moved the earlier results aside wrote and
    // move those back.
    Restored
    restore_previous_results(const std::string &dir)
    {
      namespace fs        = std::filesystem;
      const fs::path  put = fs::path(dir) / previous_results;
      std::error_code ec;
      Restored        result;
      if (!fs::is_directory(put, ec))
        return result;
      if (!fs::exists(put / "replaced", ec))
        {
          // A successful run's clearing, cut off.
          discard_previous_results(dir);
          return result;
        }
      std::ifstream list(put / "replaced");
      for (std::string line; std::getline(list, line);)
        {
          const auto space = line.find(' ');
          if (space == std::string::npos)
            continue;
          const std::string kind  = line.substr(0, space);
          const fs::path    here  = fs::path(dir) / line.substr(space + 1);
          const fs::path    aside = put / line.substr(space + 1);
          if (kind == "new")
            fs::remove_all(here, ec); // the run's own, if it wrote it
          else if (fs::exists(aside, ec))
            {
              fs::remove_all(here, ec);
              fs::create_directories(here.parent_path(), ec);
              ec.clear();
              fs::rename(aside, here, ec);
              if (ec)
                result.complete = false;
              else
                result.any = true;
            }
          // "moved" without its copy aside: back already, or never moved.
        }
      list.close();
      fs::remove(fs::path(dir) / "analytic", ec); // only if empty
      if (result.complete)
        discard_previous_results(dir);
      return result;
    }

    // A method folder is replaced whole: refuse one that holds anything a
    // run does not write there (a user's own 'sph' folder in Directory =
    // . was deleted without a word).
    void
    require_only_results(const Scene &scene, const std::filesystem::path &dir)
    {
      namespace fs = std::filesystem;
      static const std::regex ours(
        "receivers(_raw)?\\.(csv|h5)|receiver_stencils\\.csv|energy\\.csv|"
        "summary\\.json|surface\\.csv|particles(_[0-9]+\\.vtu|\\.pvd)|"
        "solution(_[0-9]+(\\.[0-9]+)?\\.(vtu|pvtu)|\\.pvd)");
      std::error_code ec;
      if (!fs::is_directory(dir, ec))
        {
          if (fs::exists(dir, ec))
            scene.fail("Output",
                       "Directory",
                       "'" + dir.string() +
                         "' is a file, where a run writes its folder of "
                         "results; move it or choose another Directory.");
          return;
        }
      for (const auto &entry : fs::directory_iterator(dir, ec))
        {
          const std::string name = entry.path().filename().string();
          if (!entry.is_regular_file(ec) || !std::regex_match(name, ours))
            scene.fail("Output",
                       "Directory",
                       "'" + dir.string() + "' holds '" + name +
                         "', which a run does not write; a run replaces that "
                         "folder whole, so move what you keep there, or "
                         "choose another Directory.");
        }
    }

    // Before any method runs, the output directory must exist and take
    // files (a run must not end with its results lost), and what an
    // earlier run left there that this one would rewrite moves aside (its
    // errors, plot and summary, and the folders of the methods that run).
    // Returns whether it created the directory.
    bool
    prepare_output_directory(const Scene &scene, std::ostream &out)
    {
      namespace fs          = std::filesystem;
      const std::string dir = output_directory(scene);
      std::error_code   ec;
      const bool        created = !fs::exists(dir, ec);
      require_writable_directory(scene, dir, true);
      const fs::path put      = fs::path(dir) / previous_results;
      const auto     restored = restore_previous_results(dir);
      if (!restored.complete)
        scene.fail("Output",
                   "Directory",
                   "an interrupted run left earlier results in '" +
                     put.string() +
                     "' that cannot be moved back; move them back by hand "
                     "(or remove that folder) and run again.");
      if (restored.any)
        out << "Restored the results in " << dir
            << " that an interrupted run had moved aside.\n";
      const auto paths = result_paths(scene);
      for (const std::string method : {"sph", "fem"})
        if (std::find(paths.begin(), paths.end(), method) != paths.end())
          require_only_results(scene, fs::path(dir) / method);
      fs::create_directories(put, ec);
      std::vector<bool> moved;
      {
        std::ofstream list(put / "replaced.tmp");
        for (const auto &p : paths)
          {
            moved.push_back(fs::exists(fs::path(dir) / p, ec));
            list << (moved.back() ? "moved " : "new ") << p << "\n";
          }
        if (!(list << std::flush))
          ec = std::make_error_code(std::errc::io_error);
      }
      if (!ec)
        fs::rename(put / "replaced.tmp", put / "replaced", ec);
      for (std::size_t i = 0; i < paths.size(); ++i)
        if (!ec && moved[i])
          {
            fs::create_directories((put / paths[i]).parent_path(), ec);
            if (!ec)
              fs::rename(fs::path(dir) / paths[i], put / paths[i], ec);
          }
      if (ec)
        {
          const std::string why = ec.message();
          restore_previous_results(dir);
          scene.fail("Output",
                     "Directory",
                     "the earlier results in '" + dir +
                       "' cannot be moved aside (" + why + ").");
        }
      fs::remove(fs::path(dir) / "analytic", ec); // only if empty
      return created;
    }

    // Overlay the traces with doc/plot_traces.py when python3-matplotlib is
    // there; a missing matplotlib only skips the picture.
    void
    plot_comparison(const Scene &scene, std::ostream &out)
    {
      if (scene.receivers.points.empty())
        {
          out << "Plot skipped (no receivers).\n";
          return;
        }
      const bool matplotlib =
        std::system("/usr/bin/python3 -c 'import matplotlib' 2>/dev/null") == 0;
      const std::string script =
        std::string(ELASTOSPH_SOURCE_DIR) + "/scripts/plot_traces.py";
      const std::string command = "/usr/bin/python3 " + shell_quoted(script) +
                                  " " + shell_quoted(scene.output.directory) +
                                  " --methods " +
                                  (scene.run_sph && scene.run_fem ? "sph,fem"
                                   : scene.run_sph                ? "sph"
                                                                  : "fem") +
                                  " > /dev/null 2>&1";
      if (!matplotlib)
        out << "Plot skipped (python3-matplotlib not available).\n";
      else if (std::system(command.c_str()) == 0)
        out << "Plot: " << scene.output.directory << "/comparison.png\n";
      else
        out << "Plot skipped: scripts/plot_traces.py failed (run it by hand "
               "to see why).\n";
    }
  } // namespace

  template <int dim>
  const Scene &
  Simulation<dim>::validate(std::ostream &out,
                            const bool    report_particles,
                            const bool    stability_guard)
  {
    domain = std::make_unique<Domain<dim>>(scene);
    std::ostringstream spacing_note;
    if (scene.run_sph && !domain->is_box())
      {
        // A mesh's vertices are up to half the Particle spacing apart: the
        // default smoothing length, the stability guard and the checks of
        // the support radius measure with their own spacing.
        const double s = particle_spacing_on(scene, *domain);
        if (std::fabs(s - scene.sph.particle_spacing) >
            1e-9 * scene.sph.particle_spacing)
          {
            spacing_note
              << "  Particle spacing " << scene.sph.particle_spacing
              << " gives particles " << s
              << " apart on this mesh (its refined longest edge): the SPH "
                 "uses "
              << s << "\n";
            scene.sph.particle_spacing = s;
          }
      }
    check_against_domain(scene, *domain);
    // A given Time step against the pulse (the stability bound needs the
    // operator: the solvers check it when the run starts).
    scene.pulse_step_limit();
    out << "Scene " << scene.source.name() << ": dimension " << dim
        << ", methods" << (scene.run_sph ? " sph" : "")
        << (scene.run_fem ? " fem" : "") << "\n"
        << "  domain " << format_point(domain->lower()) << " to "
        << format_point(domain->upper())
        << (domain->is_box() ? " (box)" : " (mesh)") << "\n"
        << "  material: rho " << scene.material.density << ", lambda "
        << scene.material.lame_lambda << ", mu " << scene.material.lame_mu
        << " (c_p " << scene.material.p_wave_speed() << ", c_s "
        << scene.material.s_wave_speed() << ", nu "
        << scene.material.poisson_ratio() << ")\n"
        << spacing_note.str();
    // How many points per wavelength the pulse gets: the shortest wave it
    // sends, the Rayleigh wave of length c_R T (the Ricker's peak period is
    // T / 2), sets the error (doc/benchmarks/lamb_3d_layer.md, c6 bump: v_z
    // errors of 0.5-1.0 at 3.7 points, 0.08-0.2 at 7.4, for summation by
    // parts and the FEM; the paper's scheme 0.37-0.97 at 7.4).
    if (scene.surface_load.active() && (scene.run_sph || domain->is_box()))
      {
        const double wavelength = pulse_wavelength(scene);
        out << "  pulse: Rayleigh wavelength "
            << (scene.surface_load.time_function == "ricker" ? "c_R T / 2"
                                                             : "c_R T")
            << " = " << std::setprecision(3) << wavelength
            << std::setprecision(6) << ",";
        double fewest = std::numeric_limits<double>::max();
        if (scene.run_sph)
          {
            fewest = wavelength / scene.sph.particle_spacing;
            out << " " << std::setprecision(2) << fewest << std::setprecision(6)
                << " particle spacings (SPH)";
          }
        if (scene.run_fem && domain->is_box())
          {
            const double cell = scene.fem.cell_size > 0
                                  ? scene.fem.cell_size
                                  : scene.sph.particle_spacing;
            const double nodes =
              wavelength * scene.fem.polynomial_degree / cell;
            fewest = std::min(fewest, nodes);
            out << (scene.run_sph ? "," : "") << " " << std::setprecision(2)
                << nodes << std::setprecision(6) << " node spacings (FEM Q"
                << scene.fem.polynomial_degree << ")";
          }
        out << "\n";
        if (fewest < 6)
          out << "  Note: under 6 points per wavelength expect errors of tens "
                 "of percent or more (the Lamb benchmark with the smooth "
                 "pulse, summation by parts and FEM Q2 / Q4: 0.5-1.0 at 3.7, "
                 "0.08-0.2 at 7.4; Scheme = paper errs more; "
                 "doc/benchmarks/lamb_3d_layer.md).\n";
      }
    if (scene.run_sph && scene.sph.scheme == Scheme::summation_by_parts)
      {
        // Its operators run along the lines of a box lattice.
        if (!domain->is_box())
          scene.fail("SPH",
                     "Scheme",
                     "summation by parts needs Geometry/Shape = box (its "
                     "operators run along the lattice lines); use Scheme = "
                     "consistent for a mesh.");
        if (scene.geometry.jitter > 0)
          scene.fail("Geometry",
                     "Particle jitter",
                     format_number(scene.geometry.jitter) +
                       " is not allowed with Scheme = summation by parts (it "
                       "needs the exact lattice); use 0 or Scheme = "
                       "consistent.");
        const double       s     = scene.sph.particle_spacing;
        const unsigned int order = scene.sph.sbp_order;
        const unsigned int least = SBPDerivative::minimum_spacings(order);
        for (unsigned int d = 0; d < dim; ++d)
          if (domain->upper()[d] - domain->lower()[d] < least * s * (1 - 1e-9))
            scene.fail(
              "SPH",
              "Particle spacing",
              format_number(s) + " leaves fewer than " + std::to_string(least) +
                " spacings along axis " + std::to_string(d) +
                " of the box; Scheme = summation by parts with "
                "Summation by parts order = " +
                std::to_string(order) + " needs at least " +
                std::to_string(least) + " (its boundary closures are " +
                std::to_string(order) + " points deep); use a smaller spacing" +
                (order == 6 ? " or Summation by parts order = 4." : "."));
      }
    // The layer is part of the domain: say where it is, and warn about
    // receivers in it (they record damped motion, not the solid's).
    const DampingLayer<dim> layer(scene, *domain);
    if (layer.active())
      {
        out << "  damping layer: width " << scene.boundary.damping_layer_width
            << " in front of the transmitting faces, d_max "
            << layer.max_coefficient() << " (strength "
            << scene.boundary.damping_layer_strength << ", power "
            << scene.boundary.damping_layer_power << ")\n";
        for (unsigned int r = 0; r < scene.receivers.points.size(); ++r)
          {
            dealii::Point<dim> x;
            for (unsigned int d = 0; d < dim; ++d)
              x[d] = scene.receivers.points[r][d];
            if (layer.coefficient(x) > 0)
              out << "  Warning: receiver " << r << " at " << format_point(x)
                  << " lies in the damping layer (d = " << layer.coefficient(x)
                  << "): it records damped motion, not the solid's.\n";
          }
      }
    // A square reaching past its box face loads only the part on the face
    // (less force than (2 Half width)^dim-1 Amplitude; no Lamb reference).
    if (scene.surface_load.active() && scene.surface_load.half_width > 0 &&
        domain->is_box() &&
        scene.surface_load.boundary_id < static_cast<int>(2 * dim))
      {
        const unsigned int normal = scene.surface_load.boundary_id / 2;
        const double       l      = scene.surface_load.half_width;
        std::string        past;
        for (unsigned int d = 0; d < dim; ++d)
          if (d != normal)
            {
              const double c = scene.surface_load.center[d];
              if (c - l < domain->lower()[d] - domain->tolerance() ||
                  c + l > domain->upper()[d] + domain->tolerance())
                past += std::string(past.empty() ? "" : ", ") + "xyz"[d] +
                        " (Center " + format_number(c) + ", the face " +
                        format_number(domain->lower()[d]) + " to " +
                        format_number(domain->upper()[d]) + ")";
            }
        if (!past.empty())
          out << "  Warning: Surface load/Half width " << format_number(l)
              << " reaches past the face in " << past
              << ": only the part on the face is loaded.\n";
      }
    // The error measures work on the receivers' samples: a coarse Interval
    // undersamples the pulse (2D default, spacing 0.5, v_y at the centre:
    // 0.387 at Interval 0.02 to 0.1 (T / 20), 0.374 at T / 10, 0.256 at
    // T / 6.7); T / 16 keeps the measure within about 2 %.
    if (scene.surface_load.active() && !scene.receivers.points.empty() &&
        scene.receivers.interval > scene.surface_load.pulse_duration / 16)
      out << "  Warning: Receivers/Interval "
          << format_number(scene.receivers.interval)
          << " samples the load's pulse (Pulse duration "
          << format_number(scene.surface_load.pulse_duration)
          << ") fewer than 16 times: the traces and their error measures "
             "undersample it; use at most "
          << format_number(scene.surface_load.pulse_duration / 16)
          << " (0: every step).\n";
    // An expression set for no boundary id acts nowhere: said, not ignored.
    if (scene.boundary.fixed_ids.empty() &&
        scene.source.line("Boundary conditions", "Fixed displacement") > 0)
      out << "  Warning: Boundary conditions/Fixed displacement is set, but "
             "no boundary id is Fixed: it acts nowhere.\n";
    if (scene.traction.boundary_ids.empty() &&
        scene.source.line("Traction", "Expression") > 0)
      out << "  Warning: Traction/Expression is set, but Traction/Boundary "
             "ids is empty: it acts nowhere.\n";
    // The automatic step knows the load pulse (Pulse duration / 4, / 16
    // with the fourth-order step, / 32 for its triangle) but not the time scale
    // of an expression: a pulse there may be sampled by a few steps only.
    if (scene.time.time_step == 0)
      {
        const std::regex uses_t("(^|[^A-Za-z0-9_])t([^A-Za-z0-9_]|$)");
        const auto       warn = [&](const std::string &subsection,
                              const std::string &entry,
                              const std::string &expression) {
          if (std::regex_search(expression, uses_t))
            out << "  Warning: " << subsection << "/" << entry << " = '"
                << expression
                << "' depends on t, but the automatic time step follows "
                         "the stability bound (and a Surface load's Pulse "
                         "duration) only: set Time/Time step so that its time "
                         "scale gets 16 or more steps.\n";
        };
        if (!scene.traction.boundary_ids.empty())
          warn("Traction", "Expression", scene.traction.expression);
        if (!scene.boundary.fixed_ids.empty())
          warn("Boundary conditions",
               "Fixed displacement",
               scene.boundary.fixed_displacement);
      }
    if (scene.run_fem && domain->is_box())
      {
        // The cell size must divide the box.
        fem_box_subdivisions(scene, *domain);
      }
    if (scene.run_sph && stability_guard)
      {
        // Protection from the stability map (doc/stability.md).
        std::vector<BoundaryKind> kinds;
        for (const auto &a : domain->boundary_areas())
          kinds.push_back(scene.boundary.kind(a.first));
        check_sph_stability(scene, kinds, out);
      }
    if (scene.run_sph && report_particles)
      {
        const auto particles = generate_particles(scene, *domain);
        out << "  SPH: " << particles.n_real() << " real particles, "
            << particles.n_virtual() << " virtual particles, spacing "
            << particles.spacing << ", h " << scene.sph.h() << " ("
            << to_string(scene.sph.kernel) << ")\n";
        const auto counts = particles.count_per_boundary_id();
        for (const auto &a : domain->boundary_areas())
          {
            const auto kind = scene.boundary.kind(a.first);
            out << "    boundary id " << a.first << ": "
                << (counts.count(a.first) ? counts.at(a.first) : 0)
                << " particles, "
                << (kind == BoundaryKind::free    ? "free"
                    : kind == BoundaryKind::fixed ? "fixed"
                                                  : "transmitting")
                << (scene.surface_load.active() &&
                        scene.surface_load.boundary_id ==
                          static_cast<int>(a.first)
                      ? ", loaded"
                      : "")
                << "\n";
          }
      }
    return scene;
  }

  template <int dim>
  void
  Simulation<dim>::set_up_methods(std::ostream &out)
  {
    if (scene.run_fem)
      {
        const FEMSolver<dim> fem(scene, *domain);
        const auto          &s = fem.summary();
        out << "  FEM: Q" << s.degree << " " << s.operator_name << ", "
            << s.n_cells << " cells, " << s.n_dofs << " DoFs, dt "
            << s.time_step << " (bound " << s.stability_bound << "), "
            << s.n_steps << " steps\n";
        // A mesh is refined until no edge is longer than the cell size:
        // said, as the SPH's spacing on a mesh is (and its points per
        // wavelength, which the box's pulse line gives).
        const double asked = scene.fem.cell_size > 0
                               ? scene.fem.cell_size
                               : scene.sph.particle_spacing;
        if (!domain->is_box() && std::fabs(s.cell_size - asked) > 1e-9 * asked)
          {
            out << "    Cell size " << asked << " gives cells of "
                << s.cell_size << " on this mesh (its refined longest edge)";
            if (scene.surface_load.active())
              out << ": " << std::setprecision(2)
                  << pulse_wavelength(scene) * s.degree / s.cell_size
                  << std::setprecision(6)
                  << " node spacings per Rayleigh wavelength (FEM Q" << s.degree
                  << ")";
            out << "\n";
          }
      }
    if (!first_rank())
      return;
    if (scene.run_sph)
      {
        const SPHSolver<dim> sph(scene, *domain);
        out << "  SPH: dt " << sph.time_step() << " (bound "
            << sph.time_step_bound() << "), "
            << std::lround(scene.time.end_time / sph.time_step()) << " steps"
            << sph.time_step_note() << "\n";
      }
    require_writable_directory(scene, output_directory(scene), false);
  }

  template <int dim>
  void
  Simulation<dim>::run(std::ostream &out)
  {
    // The scene report once, from the first rank (FEM runs on all).
    std::ostringstream other_rank;
    validate(first_rank() ? out : other_rank, false);
    // Each method's receiver series (SPH: as written and raw).
    std::vector<std::pair<std::string, ReceiverSeries<dim>>> results;
    std::vector<std::pair<std::string, SurfaceSamples<dim>>> surfaces;
    std::vector<
      std::pair<std::string, std::vector<std::pair<std::string, std::string>>>>
               summaries;
    const auto numbers =
      [](const std::vector<std::pair<std::string, double>> &v) {
        std::vector<std::pair<std::string, std::string>> s;
        for (const auto &e : v)
          s.emplace_back(e.first, format_number(e.second));
        return s;
      };
    // SPH runs on one process (it is not distributed yet); FEM on all.
    const bool root = first_rank();
    const bool parallel =
      dealii::Utilities::MPI::job_supports_mpi() &&
      dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1;
    // What fails on the first rank alone must stop the others too (they
    // would wait in the FEM's collective calls): a flag is broadcast, the
    // first rank rethrows its error, the others leave quietly.
    const auto agree = [&](const std::exception_ptr &error) {
      if (!parallel)
        {
          if (error)
            std::rethrow_exception(error);
          return;
        }
      const int failed =
        dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD,
                                          static_cast<int>(error != nullptr),
                                          0);
      if (error)
        std::rethrow_exception(error);
      if (failed)
        throw InputError("the first rank stopped the run");
    };
    // Both methods are set up (their time steps chosen and checked) before
    // either runs or anything is written, so that a scene one of them
    // refuses leaves no output behind.
    std::unique_ptr<FEMSolver<dim>> fem;
    if (scene.run_fem)
      fem = std::make_unique<FEMSolver<dim>>(scene, *domain);
    std::unique_ptr<SPHSolver<dim>> sph;
    bool                            created_directory = false;
    {
      std::exception_ptr error;
      if (root)
        try
          {
            if (scene.run_sph)
              sph = std::make_unique<SPHSolver<dim>>(scene, *domain);
            // From the first move of earlier results on, a stop signal
            // waits for the next step, to put them back (it ends the
            // set-up at once).
            defer_stop_signals();
            created_directory = prepare_output_directory(scene, out);
          }
        catch (...)
          {
            error = std::current_exception();
          }
      agree(error);
      // The other ranks' FEM stops with the first rank's, at one step.
      defer_stop_signals();
    }
    // From here on a failure (an unstable run, a write error) takes what
    // the run wrote with it: no half result stays behind.
    try
      {
        {
          std::exception_ptr error;
          if (sph)
            try
              {
                sph->run(out);
                results.emplace_back("sph",
                                     sph->traces(scene.sph.deconvolution));
                if (scene.sph.deconvolution)
                  results.emplace_back("sph_raw", sph->traces(false));
                summaries.emplace_back("sph", numbers(sph->summary()));
                surfaces.emplace_back("sph", sph->surface_samples());
                sph.reset();
              }
            catch (...)
              {
                error = std::current_exception();
              }
          agree(error);
        }
        if (fem)
          {
            fem->run(out);
            results.emplace_back("fem", fem->receivers());
            summaries.emplace_back("fem", fem->summary().entries());
            surfaces.emplace_back("fem", fem->surface_samples());
            fem.reset();
          }

        // The run's own peak resident memory (VmHWM), summed over the ranks:
        // the benchmark driver's figure (wait4's starts at the driver's size).
        double peak_memory_mb = 0;
        {
          dealii::Utilities::System::MemoryStats stats;
          dealii::Utilities::System::get_memory_stats(stats);
          peak_memory_mb = stats.VmHWM / 1024.;
          if (dealii::Utilities::MPI::job_supports_mpi())
            peak_memory_mb =
              dealii::Utilities::MPI::sum(peak_memory_mb, MPI_COMM_WORLD);
        }
        if (!root)
          return;

        // Errors against the exact solution, when the scene has one, and of
        // SPH against FEM when both ran.
        std::vector<analysis::ErrorRow> errors;
        std::string                     why;
        // Every comparison on the receivers' uniform sampling grid (the time
        // shift needs one): the references are evaluated on it, the methods'
        // traces, sampled at their own steps, are resampled to it.
        std::vector<double> times;
        {
          const double dt_out = scene.receivers.interval > 0
                                  ? scene.receivers.interval
                                  : scene.time.end_time / 400;
          for (unsigned int k = 0; k * dt_out <= scene.time.end_time + 1e-12;
               ++k)
            times.push_back(k * dt_out);
        }
        // A note where an error would be measured (against the exact
        // solution, or SPH against FEM) but the window is too short.
        const bool exact =
          !results.empty() && lamb_reference_applies(scene, &why);
        const auto gaps = exact_reference_gaps<dim>(scene);
        for (unsigned int r = 0; r < scene.receivers.points.size(); ++r)
          {
            const bool exact_short =
              exact && gaps[r].empty() &&
              !error_window_holds_samples(scene, r, times);
            const bool methods_short =
              scene.run_sph && scene.run_fem &&
              !error_window_holds_samples(scene, r, times, true);
            if (exact_short || methods_short)
              out << "Note: receiver " << r << " at "
                  << format_point(&scene.receivers.points[r][0], dim)
                  << ": its error window [0, "
                  << error_window_end(scene, r, !exact_short)
                  << "] holds fewer than two samples of the receivers' "
                     "grid (every "
                  << (times.size() > 1 ? times[1] : scene.time.end_time)
                  << "): no error for it; a smaller Receivers/Interval (or "
                     "a later Error window end) gives one.\n";
          }
        if (exact)
          {
            for (unsigned int r = 0; r < gaps.size(); ++r)
              if (!gaps[r].empty())
                out << "Note: receiver " << r << " at "
                    << format_point(&scene.receivers.points[r][0], dim)
                    << " is " << gaps[r]
                    << ": the half-space solution is not its reference, no "
                       "error.\n";
            const auto reference = lamb_reference<dim>(scene, times);
            std::filesystem::create_directories(scene.output.directory +
                                                "/analytic");
            reference.write_csv(scene.output.directory +
                                "/analytic/receivers.csv");
            for (const auto &r : results)
              for (const auto &row :
                   compare_traces(scene, reference, r.second, r.first))
                errors.push_back(row);
          }
        else if (!results.empty())
          out << "No analytic reference for this scene: " << why << ".\n";
        // SW4's surface measure at the requested times.
        std::vector<SurfaceErrorRow> surface_rows;
        if (is_lamb_problem(scene))
          for (const auto &s : surfaces)
            if (!s.second.empty())
              for (const auto &row : surface_errors(scene, s.second, s.first))
                surface_rows.push_back(row);
        if (!surface_rows.empty())
          {
            std::filesystem::create_directories(scene.output.directory);
            const std::string path =
              scene.output.directory + "/surface_errors.csv";
            std::ofstream csv(path);
            write_surface_error_csv(csv, surface_rows);
            close_checked(csv, path);
            const std::string u = dim == 3 ? "u_z" : "u_y";
            out << "Surface errors (max |" << u << " error| / max |" << u
                << "| over the free "
                   "surface, SW4's measure):\n";
            for (const auto &row : surface_rows)
              {
                out << "  " << std::setw(10) << row.method
                    << " t = " << row.time << ": ";
                if (std::isfinite(row.relative))
                  out << row.relative;
                else if (row.n_points == 0)
                  out << "undefined (no point of the top face is left: the "
                         "measure leaves out 4 resolutions plus the load's "
                         "half width around its centre, the edges and a "
                         "damping layer)";
                else
                  out << "undefined (the exact " << u
                      << " is zero there: no wave has arrived; max |error| "
                      << row.err_inf << ")";
                // Each method leaves out its own 4 resolutions around the
                // load: the rows of two methods cover different points (a
                // common radius was tried: beyond the coarser method's the
                // finer one's measure holds only the arriving front, FEM's
                // 0.059 became 0.775), so the exact field's size there is
                // printed with it.
                out << " (max |exact| " << row.sol_inf << " over "
                    << row.n_points
                    << " points beyond r = " << row.exclusion_radius
                    << " of the load centre)\n";
              }
          }
        if (scene.run_sph && scene.run_fem)
          for (const auto &row :
               compare_traces(scene,
                              resample(results.back().second, times),
                              results.front().second,
                              "sph_vs_fem",
                              true))
            errors.push_back(row);
        if (!errors.empty())
          {
            std::filesystem::create_directories(scene.output.directory);
            const std::string path = scene.output.directory + "/errors.csv";
            std::ofstream     csv(path);
            analysis::write_error_csv(csv, errors);
            close_checked(csv, path);
            out << "Errors (relative L2 over [0, window end]):\n";
            for (const auto &row : errors)
              {
                out << "  " << std::setw(10) << row.method << " receiver "
                    << row.receiver << " " << row.component << ": ";
                if (std::isfinite(row.rel_l2))
                  out << row.rel_l2 << " (max " << row.rel_max << ", shift "
                      << row.time_shift << ", window end " << row.window_end
                      << ")\n";
                else
                  out << "undefined (the reference is "
                      << (std::isnan(row.rel_l2)
                            ? "zero or below 1e-6 of its largest value in the "
                              "run"
                            : "zero")
                      << " over the window [0, " << row.window_end
                      << "]: no wave arrives before it ends)\n";
              }
          }
        if (scene.output.plot && !results.empty())
          plot_comparison(scene, out);

        std::filesystem::create_directories(scene.output.directory);
        const std::string json_path = scene.output.directory + "/summary.json";
        std::ofstream     json(json_path);
        json << std::setprecision(10)
             << "{\n  \"scene\": " << json_string(scene.source.name())
             << ",\n  \"dimension\": " << dim
             << ",\n  \"peak_memory_mb\": " << json_number(peak_memory_mb);
        for (const auto &s : summaries)
          {
            json << ",\n  \"" << s.first << "\": {";
            for (unsigned int i = 0; i < s.second.size(); ++i)
              {
                // Numbers stay numbers; anything else becomes a JSON string.
                const std::string &v      = s.second[i].second;
                char              *end    = nullptr;
                const double       x      = std::strtod(v.c_str(), &end);
                const bool         number = !v.empty() && end && *end == '\0';
                json << (i ? ", " : "") << json_string(s.second[i].first)
                     << ": "
                     << (number ? (std::isfinite(x) ? v : "null")
                                : json_string(v));
              }
            json << "}";
          }
        json << ",\n  \"errors\": [";
        for (unsigned int i = 0; i < errors.size(); ++i)
          json << (i ? "," : "")
               << "\n    {\"method\": " << json_string(errors[i].method)
               << ", \"receiver\": " << errors[i].receiver
               << ", \"component\": " << json_string(errors[i].component)
               << ", \"rel_l2\": " << json_number(errors[i].rel_l2)
               << ", \"rel_max\": " << json_number(errors[i].rel_max)
               << ", \"time_shift\": " << json_number(errors[i].time_shift)
               << ", \"correlation\": " << json_number(errors[i].correlation)
               << ", \"window_start\": " << json_number(errors[i].window_start)
               << ", \"window_end\": " << json_number(errors[i].window_end)
               << "}";
        json << "\n  ],\n  \"surface_errors\": [";
        for (unsigned int i = 0; i < surface_rows.size(); ++i)
          json << (i ? "," : "")
               << "\n    {\"method\": " << json_string(surface_rows[i].method)
               << ", \"time\": " << json_number(surface_rows[i].time)
               << ", \"points\": " << surface_rows[i].n_points
               << ", \"err_inf\": " << json_number(surface_rows[i].err_inf)
               << ", \"sol_inf\": " << json_number(surface_rows[i].sol_inf)
               << ", \"relative\": "
               << (std::isfinite(surface_rows[i].relative)
                     ? format_number(surface_rows[i].relative)
                     : std::string("null"))
               << "}";
        json << "\n  ]\n}\n";
        close_checked(json, json_path);
        out << "Summary in " << scene.output.directory << "/summary.json\n";
        discard_previous_results(output_directory(scene));
      }
    catch (...)
      {
        if (root)
          {
            bool stopped = false;
            try
              {
                throw;
              }
            catch (const InterruptedError &)
              {
                stopped = true;
              }
            catch (...)
              {}
            const auto restored =
              restore_previous_results(output_directory(scene));
            out << (stopped ? "The run stopped" : "The run failed")
                << ": its incomplete results are removed from "
                << output_directory(scene)
                << (!restored.complete
                      ? "; some earlier results could not be moved back: "
                        "they are in " +
                          output_directory(scene) + "/" + previous_results +
                          ".\n"
                    : restored.any
                      ? std::string("; the earlier results there are back.\n")
                      : std::string(".\n"));
            std::error_code ec;
            if (created_directory) // and it is empty
              std::filesystem::remove(output_directory(scene), ec);
          }
        throw;
      }
  }

  Scene
  validate_scene(const Scene  &scene,
                 std::ostream &out,
                 const bool    for_analysis,
                 const bool    set_up)
  {
    const auto check = [&](auto &&simulation) {
      Scene validated = simulation.validate(out, !for_analysis, !for_analysis);
      if (set_up)
        simulation.set_up_methods(out);
      return validated;
    };
    if (scene.dimension == 2)
      return check(Simulation<2>(scene));
    return check(Simulation<3>(scene));
  }

  void
  require_writable_directory(const Scene       &scene,
                             const std::string &directory,
                             const bool         create)
  {
    namespace fs = std::filesystem;
    std::error_code ec;
    std::string     why;
    if (create)
      {
        fs::create_directories(directory, ec);
        if (ec)
          why = ec.message();
        else if (!fs::is_directory(directory, ec))
          why = "not a folder";
        else
          {
            // access() can pass where a write fails (a read-only mount
            // seen by root): write a file.
            const std::string probe = directory + "/.elastosph_write_test";
            bool              wrote;
            {
              std::ofstream f(probe);
              wrote = static_cast<bool>(f << "x" << std::flush);
            }
            fs::remove(probe, ec);
            if (!wrote)
              why = "a file cannot be written there";
          }
      }
    else
      {
        // The first existing folder on its path must take a new entry:
        // one is made and removed at once (access() passes for root where
        // the file system refuses, /proc).
        fs::path dir = fs::absolute(directory, ec);
        while (!dir.empty() && !fs::exists(dir, ec) && dir != dir.parent_path())
          dir = dir.parent_path();
        const fs::path probe =
          dir / (".elastosph_probe_" + std::to_string(::getpid()));
        if (!fs::is_directory(dir, ec))
          why = "'" + dir.string() + "' is not a folder";
        else if (::access(dir.c_str(), W_OK | X_OK) != 0)
          why = "'" + dir.string() + "' is not writable";
        else if (!fs::create_directory(probe, ec) || ec)
          why = "'" + dir.string() + "' takes no new folder" +
                (ec ? ": " + ec.message() : std::string());
        else
          fs::remove(probe, ec);
      }
    if (!why.empty())
      scene.fail("Output",
                 "Directory",
                 "'" + directory + "' cannot be created or written to (" + why +
                   ").");
  }

  bool
  first_rank()
  {
    return !dealii::Utilities::MPI::job_supports_mpi() ||
           dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  }

  void
  run_scene(const Scene &scene, std::ostream &out)
  {
    if (scene.dimension == 2)
      Simulation<2>(scene).run(out);
    else
      Simulation<3>(scene).run(out);
  }

  template class Simulation<2>;
  template class Simulation<3>;
} // namespace elastosph
