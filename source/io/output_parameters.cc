#include <elastosph/base/text.h>
#include <elastosph/io/output_parameters.h>

#include <deal.II/base/parameter_handler.h>

namespace elastosph
{
  void
  ReceiverParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Receivers");
    prm.declare_entry("Points",
                      "0, 0, 0; 2, 0, 0",
                      Patterns::Anything(),
                      "Receiver positions, separated by ';', each with one "
                      "coordinate per dimension separated by ','. Each must "
                      "lie in the domain (its boundary included). SPH reads a "
                      "receiver on a particle from it, one between particles "
                      "by quadratic moving least squares over the particles "
                      "within 3 spacings (less accurate than on a particle: "
                      "0.008 against 0.005 on the 2D Lamb scene at spacing "
                      "0.125). 2D default on the default box: 0, 0; 2, 0.");
    prm.declare_entry("Interval",
                      "0.02",
                      Patterns::Double(0.0),
                      "Time between receiver samples (time), at most End "
                      "time; 0: every step (so is the default on a run "
                      "shorter than it). Each sample is taken at the first "
                      "step at or after a multiple of it, at that step's own "
                      "time, so that it is uniform only when it is a multiple "
                      "of the step; the error measures resample every trace "
                      "to its uniform grid, so an Interval above Surface "
                      "load/Pulse duration / 16 undersamples the pulse (a "
                      "warning says so).");
    prm.declare_entry("Error window end",
                      "0",
                      Patterns::Double(0.0),
                      "End of the time window of the error measures (time), "
                      "capped at End time; 0: against an analytic reference "
                      "the time a P wave from the load centre, reflected once "
                      "at a face of the box other than the top (free) face, "
                      "reaches the receiver (on a Gmsh mesh, and without a "
                      "surface load: End time), SPH against FEM End time "
                      "(both model the same box, reflections included). From "
                      "the edge of a square load the reflection can arrive up "
                      "to Half width sqrt(2) / c_p earlier (doc/benchmarks.md, "
                      "\"Convergence\").");
    prm.declare_entry("Surface times",
                      "",
                      Patterns::Anything(),
                      "Comma list of times at which the vertical displacement "
                      "of every point of the free surface is recorded "
                      "(<method>/surface.csv) and, for Lamb scenes, compared "
                      "with the exact solution as SW4 does: max |error| / max "
                      "|exact| over the free surface without the points within "
                      "4 spacings (FEM: node distances) plus the half width of "
                      "the load centre, those on other faces and those in a "
                      "damping layer (surface_errors.csv). Empty: none.");
    prm.leave_subsection();
  }

  void
  ReceiverParameters::parse_parameters(dealii::ParameterHandler &prm,
                                       const unsigned int        dim)
  {
    prm.enter_subsection("Receivers");
    points.clear();
    for (const auto &p : split_list(prm.get("Points"), ';'))
      points.push_back(parse_numbers(p, "Points", dim));
    interval         = prm.get_double("Interval");
    error_window_end = prm.get_double("Error window end");
    surface_times    = parse_numbers(prm.get("Surface times"), "Surface times");

    prm.leave_subsection();
  }

  void
  OutputParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Output");
    prm.declare_entry("Directory",
                      "output",
                      Patterns::Anything(),
                      "Folder for all results (created if missing); relative "
                      "to the working directory.");
    prm.declare_entry("Snapshot interval",
                      "0",
                      Patterns::Double(0.0),
                      "Time between VTU field snapshots (time), at most End "
                      "time; 0: none. Written at t = 0 and the first step at "
                      "or after every multiple of it.");
    prm.declare_entry("Energy interval",
                      "10",
                      Patterns::Integer(0),
                      "Steps between rows of energy.csv; 0: no energy file.");
    prm.declare_entry("Plot",
                      "true",
                      Patterns::Bool(),
                      "Draw comparison plots with python3-matplotlib when it "
                      "is installed.");
    prm.leave_subsection();
  }

  void
  OutputParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    directory         = prm.get("Directory");
    snapshot_interval = prm.get_double("Snapshot interval");
    energy_interval   = prm.get_integer("Energy interval");
    plot              = prm.get_bool("Plot");
    prm.leave_subsection();
  }
} // namespace elastosph
