#include <elastosph/base/exceptions.h>
#include <elastosph/base/text.h>
#include <elastosph/scene/input_check.h>
#include <elastosph/scene/scene.h>

#include <deal.II/base/function_parser.h>
#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <tuple>

namespace elastosph
{
  SceneSource::SceneSource(std::string         name,
                           std::string         text,
                           const unsigned long own_lines)
    : file_name(std::move(name))
    , content(std::move(text))
    , own_lines(own_lines)
  {}

  std::string
  SceneSource::where(const std::string &subsection,
                     const std::string &entry) const
  {
    const unsigned int found = line(subsection, entry);
    if (found == 0)
      return file_name + " (default value)";
    std::istringstream in(content);
    std::string        text;
    for (unsigned int i = 0; i < found; ++i)
      std::getline(in, text);
    return line_place(file_name,
                      text.substr(0, text.find('#')),
                      found,
                      own_lines);
  }

  unsigned int
  SceneSource::line(const std::string &subsection,
                    const std::string &entry) const
  {
    // Follow "subsection"/"end" to know the section of each "set" line.
    std::vector<std::string> stack;
    unsigned int             found = 0;
    const auto               join  = [&stack]() {
      std::string s;
      for (const auto &part : stack)
        s += (s.empty() ? "" : "/") + part;
      return s;
    };
    for (const auto &l : prm_lines(content))
      if (l.keyword == "subsection")
        stack.push_back(prm_name(l));
      else if (l.keyword == "end" && !stack.empty())
        stack.pop_back();
      else if (l.keyword == "set" && prm_name(l) == entry &&
               join() == subsection)
        found = l.number;
    return found;
  }

  void
  Scene::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.declare_entry("Dimension",
                      "3",
                      Patterns::Integer(2, 3),
                      "Space dimension: 2 (plane strain) or 3.");
    prm.declare_entry("Methods",
                      "sph",
                      Patterns::MultipleSelection("sph|fem"),
                      "Comma list of the methods to run on this scene: sph "
                      "(very-weak-form SPH), fem (deal.II spectral-element "
                      "reference).");
    Material::declare_parameters(prm);
    GeometryParameters::declare_parameters(prm);
    SPHParameters::declare_parameters(prm);
    FEMParameters::declare_parameters(prm);
    BoundaryParameters::declare_parameters(prm);
    SurfaceLoadParameters::declare_parameters(prm);
    TractionParameters::declare_parameters(prm);
    TimeParameters::declare_parameters(prm);
    ReceiverParameters::declare_parameters(prm);
    OutputParameters::declare_parameters(prm);
  }

  void
  Scene::fail(const std::string &subsection,
              const std::string &entry,
              const std::string &what) const
  {
    throw InputError(
      source.where(subsection, entry) + ": entry '" + entry + "'" +
      (subsection.empty() ? "" : " in subsection '" + subsection + "'") + ": " +
      what);
  }

  double
  Scene::pulse_step_limit() const
  {
    // A pulse shorter than a step or two is sampled at zero or not at all:
    // a silent all-zero run.
    if (!surface_load.active())
      return std::numeric_limits<double>::infinity();
    const double limit = surface_load.pulse_duration / 4;
    if (time.time_step > limit && !time.force_time_step)
      fail("Time",
           "Time step",
           format_number(time.time_step) +
             " is longer than a quarter of Surface load/Pulse duration " +
             format_number(surface_load.pulse_duration) +
             ": the load would be sampled at fewer than four steps. Use at "
             "most " +
             format_number(limit) + ", or set Force time step = true.");
    return limit;
  }

  namespace
  {
    // Check that a muparser expression list has dim components and parses
    // (its values are checked where they are used, at the particles and
    // face quadrature points: the origin need not be on the face).
    void
    check_expression(const Scene       &scene,
                     const std::string &subsection,
                     const std::string &entry,
                     const std::string &expression)
    {
      const auto parts = split_list(expression, ';');
      if (parts.size() != scene.dimension)
        scene.fail(subsection,
                   entry,
                   "'" + expression + "' has " + std::to_string(parts.size()) +
                     " components separated by ';', but the dimension is " +
                     std::to_string(scene.dimension) + ".");
      // deal.II's FunctionParser prints muparser's own report of a syntax
      // error to std::cerr before it throws; the message below says it once.
      std::ostringstream muparser_report;
      struct Silence
      {
        std::streambuf *saved;
        ~Silence()
        {
          std::cerr.rdbuf(saved);
        }
      } silence{std::cerr.rdbuf(muparser_report.rdbuf())};
      try
        {
          const std::string vars = scene.dimension == 2 ? "x,y,t" : "x,y,z,t";
          // muparser parses lazily: evaluate once to surface errors now.
          if (scene.dimension == 2)
            {
              dealii::FunctionParser<2> f(2);
              f.initialize(vars, parts, expression_constants(), true);
              for (unsigned int c = 0; c < 2; ++c)
                f.value(dealii::Point<2>(), c);
            }
          else
            {
              dealii::FunctionParser<3> f(3);
              f.initialize(vars, parts, expression_constants(), true);
              for (unsigned int c = 0; c < 3; ++c)
                f.value(dealii::Point<3>(), c);
            }
        }
      catch (const dealii::ExceptionBase &e)
        {
          std::ostringstream info;
          e.print_info(info);
          scene.fail(subsection,
                     entry,
                     "'" + expression + "' is not a valid expression in " +
                       (scene.dimension == 2 ? "x, y, t" : "x, y, z, t") +
                       ": " + info.str());
        }
    }
  } // namespace

  void
  Scene::parse_parameters(dealii::ParameterHandler &prm)
  {
    dimension = prm.get_integer("Dimension");
    // The declared defaults are the 3D Lamb scene's; in 2D the entries a
    // scene leaves at them take the same scene's 2D form (y is the depth
    // axis, id 3 the top face), so that 'set Dimension = 2' alone is the 2D
    // problem instead of one refusal per 3-component default.
    // On a mesh the ids are the mesh's tags and the points its own: only the
    // expressions change there; the load centre and the receivers only
    // with the default box, whose top face they lie on.
    prm.enter_subsection("Geometry");
    const bool box = prm.get("Shape") == "box";
    prm.leave_subsection();
    const bool default_box = box &&
                             source.line("Geometry", "Lower corner") == 0 &&
                             source.line("Geometry", "Upper corner") == 0;
    if (dimension == 2)
      for (const auto &[section, entry, value, applies] :
           std::vector<std::tuple<std::string, std::string, std::string, bool>>{
             {"Geometry", "Lower corner", "-3.5, -7", box},
             {"Geometry", "Upper corner", "3.5, 0", box},
             {"Surface load", "Center", "0, 0", default_box},
             {"Surface load", "Boundary id", "3", box},
             {"Boundary conditions", "Fixed displacement", "0; 0", true},
             {"Traction", "Expression", "0; 0", true},
             {"Receivers", "Points", "0, 0; 2, 0", default_box}})
        if (applies && source.line(section, entry) == 0)
          {
            prm.enter_subsection(section);
            prm.set(entry, value);
            prm.leave_subsection();
          }
    const auto methods = split_list(prm.get("Methods"), ',');
    run_sph = std::find(methods.begin(), methods.end(), "sph") != methods.end();
    run_fem = std::find(methods.begin(), methods.end(), "fem") != methods.end();
    if (!run_sph && !run_fem)
      fail("", "Methods", "no method selected; allowed: sph, fem.");

    // Parse section by section so a bad value names its section.
    const auto guarded = [this](const std::string &section, auto &&parse) {
      try
        {
          parse();
        }
      catch (const InputError &e)
        {
          // e.what() is "Entry 'X': ...": in the form of fail(), with the
          // line of X.
          const std::string msg   = e.what();
          const auto        start = msg.find('\'') + 1;
          const auto        close = msg.find('\'', start);
          const auto        entry = msg.substr(start, close - start);
          const auto        rest  = msg.find(": ", close);
          if (msg.rfind("Entry '", 0) != 0 || rest == std::string::npos)
            throw InputError(source.where(section, entry) + ": " + msg +
                             " (subsection '" + section + "')");
          fail(section, entry, msg.substr(rest + 2));
        }
    };
    guarded("Material", [&] { material.parse_parameters(prm); });
    guarded("Geometry", [&] { geometry.parse_parameters(prm, dimension); });
    guarded("SPH", [&] { sph.parse_parameters(prm); });
    guarded("FEM", [&] { fem.parse_parameters(prm); });
    guarded("Boundary conditions", [&] { boundary.parse_parameters(prm); });
    guarded("Surface load",
            [&] { surface_load.parse_parameters(prm, dimension); });
    guarded("Traction", [&] { traction.parse_parameters(prm); });
    guarded("Time", [&] { time.parse_parameters(prm); });
    guarded("Receivers", [&] { receivers.parse_parameters(prm, dimension); });
    guarded("Output", [&] { output.parse_parameters(prm); });

    // The ablation switches belong to the paper's scheme: another scheme
    // refuses a value other than the default (a full parameter dump, which
    // writes every default, is a valid scene).
    dealii::ParameterHandler defaults;
    SPHParameters::declare_parameters(defaults);
    defaults.enter_subsection("SPH");
    prm.enter_subsection("SPH");
    if (sph.scheme != Scheme::paper)
      for (const char *entry : {"Volume correction",
                                "Area correction",
                                "Kernel correction",
                                "Virtual layers",
                                "Traction quadrature",
                                "Area rule"})
        if (prm.get(entry) != defaults.get(entry))
          fail("SPH",
               entry,
               std::string("applies to Scheme = paper only (it selects an "
                           "ablation of the paper's scheme); the ") +
                 (sph.scheme == Scheme::weak_form
                    ? "weak form uses lumped volumes, no virtual particles, "
                      "no kernel correction and the nodal load"
                  : sph.scheme == Scheme::summation_by_parts
                    ? "summation-by-parts scheme uses its norm as volumes "
                      "and face weights and the nodal load"
                    : "consistent scheme has its own quadrature") +
                 ". Remove the line or set Scheme = paper.");
    // Eq. 35 sharpens kernel averages; the other schemes' values are point
    // values, and without the paper's virtual particles and kernel
    // correction it multiplied them near the faces (8x at the 2D default's
    // load centre).
    if (sph.scheme != Scheme::paper && prm.get("Deconvolution") == "true")
      fail("SPH",
           "Deconvolution",
           "true applies to Scheme = paper only: eq. 35 sharpens kernel "
           "averages, while this scheme's particle values are point values "
           "(and without virtual particles and the kernel correction it "
           "would inflate the values near the faces); use auto or false.");
    prm.leave_subsection();

    if (sph.stabilization > 0 && sph.scheme != Scheme::consistent)
      fail("SPH",
           "Stabilization",
           format_number(sph.stabilization) +
             " needs Scheme = consistent (it damps by the residual of that "
             "scheme's quadratic-reproducing weights); use 0.");

    // The default 0.02 on a shorter run: every step.
    if (receivers.interval > time.end_time &&
        source.line("Receivers", "Interval") == 0)
      receivers.interval = 0;
    // An interval past the end would leave only the state at t = 0.
    const auto at_most_end_time = [this](const std::string &section,
                                         const std::string &entry,
                                         const double       value,
                                         const std::string &zero_means) {
      if (value > time.end_time)
        fail(section,
             entry,
             format_number(value) + " is longer than Time/End time " +
               format_number(time.end_time) +
               ": only the state at t = 0 would be written. Use at most End "
               "time, or 0 for " +
               zero_means + ".");
    };
    // The step counters are 32-bit, and a billion steps take days: a step
    // that small is a slip (1e-9 for 1e-3), refused before it wraps.
    if (time.time_step > 0 && time.end_time / time.time_step > 1e9)
      fail("Time",
           "Time step",
           format_number(time.time_step) + " takes " +
             format_number(std::ceil(time.end_time / time.time_step)) +
             " steps to End time " + format_number(time.end_time) +
             "; at most 1e9 are allowed (0 chooses the stable step).");
    at_most_end_time("Receivers", "Interval", receivers.interval, "every step");
    at_most_end_time("Output",
                     "Snapshot interval",
                     output.snapshot_interval,
                     "no snapshots");
    for (const double t : receivers.surface_times)
      if (!(t >= 0 && t <= time.end_time))
        fail("Receivers",
             "Surface times",
             "time " + format_number(t) + " lies outside [0, End time = " +
               format_number(time.end_time) + "].");
    if (geometry.shape == Shape::box)
      for (unsigned int d = 0; d < dimension; ++d)
        if (!(geometry.lower_corner[d] < geometry.upper_corner[d]))
          {
            // Blame the corner the scene sets last (Upper when neither).
            const bool lower = source.line("Geometry", "Lower corner") >
                               source.line("Geometry", "Upper corner");
            fail("Geometry",
                 lower ? "Lower corner" : "Upper corner",
                 "coordinate " + std::to_string(d) + " (" +
                   format_number(lower ? geometry.lower_corner[d]
                                       : geometry.upper_corner[d]) +
                   ") must be " + (lower ? "smaller" : "larger") +
                   " than that of " + (lower ? "Upper" : "Lower") +
                   " corner (" +
                   format_number(lower ? geometry.upper_corner[d]
                                       : geometry.lower_corner[d]) +
                   ").");
          }
    if (geometry.shape == Shape::gmsh)
      {
        if (geometry.mesh_file.empty())
          fail("Geometry", "Mesh file", "Shape = gmsh needs a Mesh file.");
        if (!std::ifstream(mesh_path()))
          fail("Geometry", "Mesh file", "cannot open '" + mesh_path() + "'.");
      }

    // A boundary id has one condition.
    const std::vector<std::pair<std::string, std::vector<unsigned int>>> lists =
      {{"Free", boundary.free_ids},
       {"Fixed", boundary.fixed_ids},
       {"Transmitting", boundary.transmitting_ids}};
    for (unsigned int i = 0; i < lists.size(); ++i)
      for (unsigned int j = i + 1; j < lists.size(); ++j)
        for (const auto id : lists[i].second)
          if (std::count(lists[j].second.begin(), lists[j].second.end(), id))
            fail("Boundary conditions",
                 lists[j].first,
                 "boundary id " + std::to_string(id) + " is also listed in '" +
                   lists[i].first + "' (" +
                   source.where("Boundary conditions", lists[i].first) +
                   "); each id gets one condition.");
    check_damping_layer();
    if (!boundary.fixed_ids.empty())
      check_expression(*this,
                       "Boundary conditions",
                       "Fixed displacement",
                       boundary.fixed_displacement);

    if (surface_load.active())
      {
        if (surface_load.boundary_id >= 0 &&
            boundary.kind(surface_load.boundary_id) != BoundaryKind::free)
          fail("Surface load",
               "Boundary id",
               "boundary id " + std::to_string(surface_load.boundary_id) +
                 " is fixed or transmitting; a surface load acts on a free "
                 "boundary id.");
      }
    if (!traction.boundary_ids.empty())
      {
        for (const auto id : traction.boundary_ids)
          if (boundary.kind(id) != BoundaryKind::free)
            fail("Traction",
                 "Boundary ids",
                 "boundary id " + std::to_string(id) +
                   " is fixed or transmitting; a traction acts on a free "
                   "boundary id.");
        check_expression(*this, "Traction", "Expression", traction.expression);
      }
    if (output.directory.empty())
      fail("Output", "Directory", "must not be empty.");
  }

  void
  Scene::check_damping_layer() const
  {
    const double L = boundary.damping_layer_width;
    if (!(L > 0))
      return;
    const std::string section = "Boundary conditions";
    const std::string entry   = "Damping layer width";
    if (geometry.shape != Shape::box)
      fail(section,
           entry,
           format_number(L) +
             ": a damping layer needs Geometry / Shape = box (its profile "
             "is the distance to the transmitting box faces); use 0 on a "
             "Gmsh mesh.");
    if (boundary.transmitting_ids.empty())
      fail(section,
           entry,
           format_number(L) +
             ": a damping layer lies in front of the Transmitting faces, and "
             "there are none; list them in Transmitting or use 0.");
    if (!(boundary.damping_layer_strength > 0))
      fail(section,
           "Damping layer strength",
           "must be > 0 with a damping layer (Damping layer width = " +
             format_number(L) + "), got 0.");
    // The layer must leave an undamped interior on every axis: L below the
    // box side, or below half of it between two transmitting faces.
    const char *names[3] = {"x", "y", "z"};
    for (unsigned int d = 0; d < dimension; ++d)
      {
        const auto &ids = boundary.transmitting_ids;
        const auto  has = [&ids](const unsigned int id) {
          return std::find(ids.begin(), ids.end(), id) != ids.end() ? 1u : 0u;
        };
        const unsigned int n_faces = has(2 * d) + has(2 * d + 1);
        const double side = geometry.upper_corner[d] - geometry.lower_corner[d];
        if (n_faces > 0 && !(n_faces * L < side))
          fail(section,
               entry,
               format_number(L) + " leaves no undamped interior along " +
                 names[d] + ": the box is " + format_number(side) +
                 " long there with " +
                 (n_faces == 2 ? "transmitting faces at both ends, so the "
                                 "width must be below half of it (" +
                                   format_number(side / 2) + ")."
                               : "one transmitting face, so the width must "
                                 "be below " +
                                   format_number(side) + ".") +
                 " Enlarge the box by the layer width instead.");
      }
  }

  std::string
  Scene::mesh_path() const
  {
    if (geometry.mesh_file.empty() || geometry.mesh_file.front() == '/')
      return geometry.mesh_file;
    const auto slash = source.name().rfind('/');
    if (slash == std::string::npos || source.name() == "-")
      return geometry.mesh_file;
    return source.name().substr(0, slash + 1) + geometry.mesh_file;
  }

  namespace
  {
    Scene
    parse_text(const std::string  &text,
               const std::string  &name,
               const unsigned long own_lines = 0)
    {
      dealii::ParameterHandler prm;
      Scene::declare_parameters(prm);
      std::istringstream in(text);
      try
        {
          // Never skip undefined entries: a typo must fail.
          prm.parse_input(in, name, "", false);
        }
      catch (const dealii::ExceptionBase &e)
        {
          // deal.II's message names neither the subsection nor what is
          // declared there: say both (file:line, as the project's own
          // checks do).
          std::ostringstream info;
          e.print_info(info);
          throw InputError(
            parse_error_message(prm, text, name, info.str(), own_lines));
        }
      Scene scene;
      scene.source = SceneSource(name, text, own_lines);
      scene.parse_parameters(prm);
      return scene;
    }
  } // namespace

  Scene
  read_scene(const std::string &file_name, const std::string &extra_lines)
  {
    const std::string base = read_scene_text(file_name) + "\n";
    return parse_text(base + extra_lines,
                      scene_display_name(file_name),
                      extra_lines.empty()
                        ? 0
                        : std::count(base.begin(), base.end(), '\n'));
  }

  std::string
  read_scene_text(const std::string &file_name, const std::string &kind)
  {
    std::ostringstream text;
    if (file_name == "-")
      text << std::cin.rdbuf();
    else
      {
        // An ifstream opens a directory and reads nothing from it.
        if (std::filesystem::is_directory(file_name))
          throw InputError("Cannot read " + kind + " file '" + file_name +
                           "': it is a directory.");
        std::ifstream in(file_name);
        if (!in)
          throw InputError("Cannot open " + kind + " file '" + file_name +
                           "'.");
        text << in.rdbuf();
      }
    return text.str();
  }

  std::string
  scene_display_name(const std::string &file_name)
  {
    return file_name == "-" ? "<stdin>" : file_name;
  }

  Scene
  read_scene_from_string(const std::string &text, const std::string &name)
  {
    return parse_text(text, name);
  }

  void
  print_parameters(std::ostream &out)
  {
    dealii::ParameterHandler prm;
    Scene::declare_parameters(prm);
    prm.print_parameters(out, dealii::ParameterHandler::PRM);
  }
} // namespace elastosph
