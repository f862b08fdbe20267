#include <elastosph/base/exceptions.h>
#include <elastosph/base/text.h>
#include <elastosph/boundary/boundary_parameters.h>

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <cmath>

namespace elastosph
{
  std::vector<unsigned int>
  parse_boundary_ids(const std::string &text, const std::string &entry)
  {
    std::vector<unsigned int> ids;
    for (const double v : parse_numbers(text, entry))
      {
        if (v < 0 || v > 255 || v != std::floor(v))
          throw InputError("Entry '" + entry + "': '" + format_number(v) +
                           "' is not a boundary id (an integer from 0 to "
                           "255).");
        ids.push_back(static_cast<unsigned int>(v));
      }
    return ids;
  }

  BoundaryKind
  BoundaryParameters::kind(const unsigned int id) const
  {
    const auto has = [id](const std::vector<unsigned int> &v) {
      return std::find(v.begin(), v.end(), id) != v.end();
    };
    if (has(fixed_ids))
      return BoundaryKind::fixed;
    if (has(transmitting_ids))
      return BoundaryKind::transmitting;
    return BoundaryKind::free;
  }

  void
  BoundaryParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Boundary conditions");
    prm.declare_entry("Free",
                      "",
                      Patterns::Anything(),
                      "Boundary ids with zero traction (comma-separated). Ids "
                      "listed nowhere are free as well; tractions from the "
                      "Surface load and Traction sections act on free ids.");
    prm.declare_entry("Fixed",
                      "",
                      Patterns::Anything(),
                      "Boundary ids with prescribed displacement (Dirichlet, "
                      "eq. 30), given by Fixed displacement.");
    prm.declare_entry("Fixed displacement",
                      "0; 0; 0",
                      Patterns::Anything(),
                      "Displacement g(x, t) on the Fixed ids: one muparser "
                      "expression per component separated by ';', variables "
                      "x, y, z (3D) and t, the constant pi, functions such as "
                      "sin, cos, exp, sqrt, abs, min, max and c ? a : b. 2D "
                      "default: 0; 0.");
    prm.declare_entry("Transmitting",
                      "",
                      Patterns::Anything(),
                      "Boundary ids with Lysmer-Kuhlemeyer viscous dashpots "
                      "(eq. 31-32): sigma_n = -rho c_p v_n, sigma_t = -rho "
                      "c_s v_t.");
    // The layer's entries: read by boundary/damping_layer.cc, checked
    // against the geometry in Scene::parse_parameters.
    prm.declare_entry(
      "Damping layer width",
      "0",
      Patterns::Double(0.0),
      "Thickness L (length) of a damping layer (sponge) in front of the "
      "Transmitting faces of a box: the momentum equation gets -rho d(x) v "
      "with d = d_max xi^p, xi = 1 - (distance to the nearest transmitting "
      "face) / L, and d = 0 farther in. The layer is part of the domain: "
      "enlarge the box by L on every transmitting side; receivers inside it "
      "record damped motion, not the solid's. At the faces the dashpots "
      "become sigma = -rho C (v + d/2 u), the outgoing condition of the "
      "damped medium. Both methods apply it (SPH per particle, FEM per node "
      "of the lumped mass), the damping implicitly like the dashpots, and "
      "count its dissipation as absorbed energy. Boxes only. 0: no layer "
      "(no cost). Make L about a dominant wavelength: for the Lamb "
      "benchmark's pulse (c6 bump, duration 2) L = 1.5 around the paper's "
      "box absorbs well, L = 1 inside it "
      "reflects more than the bare dashpots (doc/benchmarks.md, whole "
      "trace). Measured reflections in doc/theory.md.");
    prm.declare_entry(
      "Damping layer strength",
      "6",
      Patterns::Double(0.0),
      "a in d_max = a c_p / L (dimensionless), > 0 with a layer. Crossing the "
      "layer and back, a high-frequency P wave loses the factor "
      "exp(-a / (p + 1)) in amplitude, an S wave exp(-a c_p / ((p + 1) "
      "c_s)); a strong layer reflects at its own gradient instead, more so "
      "when L is short against the wavelength. The default 6 (p = 2) suits "
      "the SPH schemes, whose dashpots reflect much (0.21 -> 0.017 at normal "
      "incidence, 0.095 -> 0.018 at 45 degrees with L = 1.1 dominant P "
      "wavelengths); the FEM's dashpots reflect little, and a = 2 to 3 "
      "serves it better (doc/theory.md, Damping layer).");
    prm.declare_entry("Damping layer power",
                      "2",
                      Patterns::Double(0.0, 10.0),
                      "p in d = d_max xi^p, the grading of the layer, in "
                      "[0, 10]: 0 is a step (reflects at the layer's inner "
                      "edge), 2 the usual quadratic profile.");
    prm.leave_subsection();
  }

  void
  BoundaryParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Boundary conditions");
    free_ids  = parse_boundary_ids(prm.get("Free"), "Free");
    fixed_ids = parse_boundary_ids(prm.get("Fixed"), "Fixed");
    transmitting_ids =
      parse_boundary_ids(prm.get("Transmitting"), "Transmitting");
    fixed_displacement     = prm.get("Fixed displacement");
    damping_layer_width    = prm.get_double("Damping layer width");
    damping_layer_strength = prm.get_double("Damping layer strength");
    damping_layer_power    = prm.get_double("Damping layer power");
    prm.leave_subsection();
  }

  void
  SurfaceLoadParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Surface load");
    prm.declare_entry("Boundary id",
                      "5",
                      Patterns::Integer(-1, 255),
                      "Boundary id of the loaded face; -1: no surface load. "
                      "It must be a free id. 2D box default: 3 (the top "
                      "face).");
    prm.declare_entry("Center",
                      "0, 0, 0",
                      Patterns::Anything(),
                      "Centre of the loaded square (a point on the face). 2D "
                      "default on the default box: 0, 0.");
    prm.declare_entry("Half width",
                      "0.5",
                      Patterns::Double(0.0),
                      "Half side l of the loaded square (length; 2D: half "
                      "width of the strip); 0 makes it a point force of "
                      "magnitude Amplitude.");
    prm.declare_entry("Amplitude",
                      "1",
                      Patterns::Double(),
                      "Traction magnitude A (stress; force for a point "
                      "force). The traction is vertical, (0, 0, -A f(t)) (2D: "
                      "(0, -A f(t))), on whichever face Boundary id names; "
                      "on the top face, the Lamb problem's, it pushes into "
                      "the body.");
    prm.declare_entry("Time function",
                      "triangle",
                      Patterns::Selection("triangle|c6 bump|ricker"),
                      "f(t) with duration T: triangle rises linearly to 1 at "
                      "T/2 and back to 0 at T (the paper, T = 2); c6 bump is "
                      "16384 (t/T)^7 (1 - t/T)^7 on [0, T] (peak 1 at T/2); "
                      "ricker is the Ricker wavelet centred at T/2 with peak "
                      "frequency 2/T.");
    prm.declare_entry("Pulse duration",
                      "2",
                      positive_number(),
                      "Duration T of the time function (time), > 0.");
    prm.leave_subsection();
  }

  void
  SurfaceLoadParameters::parse_parameters(dealii::ParameterHandler &prm,
                                          const unsigned int        dim)
  {
    prm.enter_subsection("Surface load");
    boundary_id = prm.get_integer("Boundary id");
    half_width  = prm.get_double("Half width");
    amplitude   = prm.get_double("Amplitude");
    // dim components only where there is a load to centre.
    try
      {
        center = parse_numbers(prm.get("Center"), "Center", active() ? dim : 0);
      }
    catch (const InputError &e)
      {
        // The defaults describe the 3D Lamb load: a 2D scene without a
        // Surface load section meets them here.
        if (prm.get("Center") != "0, 0, 0")
          throw;
        throw InputError(
          std::string(e.what()) +
          " That is the 3D default (the Lamb load's centre), which only the "
          "default box replaces in 2D: a 2D scene with its own corners or a "
          "mesh sets its own Center, two coordinates of a point on the "
          "loaded face (e.g. set Center = 0, 0), or Surface load/Boundary id "
          "= -1 for no surface load.");
      }
    time_function  = prm.get("Time function");
    pulse_duration = prm.get_double("Pulse duration");
    prm.leave_subsection();
  }

  void
  TractionParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Traction");
    prm.declare_entry("Boundary ids",
                      "",
                      Patterns::Anything(),
                      "Free boundary ids on which Expression acts (empty: "
                      "none).");
    prm.declare_entry("Expression",
                      "0; 0; 0",
                      Patterns::Anything(),
                      "Traction T(x, t) (stress), one muparser expression per "
                      "component separated by ';', variables x, y, z (3D) "
                      "and t, the constant pi, functions such as sin, cos, "
                      "exp, sqrt, abs, min, max and c ? a : b. The automatic "
                      "time step does not see its time scale: set Time / "
                      "Time step for a pulse. The FEM integrates T with "
                      "Gauss quadrature on each face cell; the SPH samples "
                      "it at the face particles (times their face weights), "
                      "so a T that jumps is loaded by the particles it "
                      "happens to cover: a strip written as abs(x) <= 0.5 "
                      "puts 1.5x, abs(x) < 0.5 0.5x the force on a lattice "
                      "whose particles lie on x = +-0.5. For a square or "
                      "strip load use Surface load (exact moments), or a "
                      "smooth T. 2D default: 0; 0.");
    prm.leave_subsection();
  }

  void
  TractionParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Traction");
    boundary_ids = parse_boundary_ids(prm.get("Boundary ids"), "Boundary ids");
    expression   = prm.get("Expression");
    prm.leave_subsection();
  }
} // namespace elastosph
