#include <elastosph/base/text.h>
#include <elastosph/time/time_parameters.h>

#include <deal.II/base/parameter_handler.h>

namespace elastosph
{
  void
  TimeParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Time");
    prm.declare_entry("End time",
                      "8",
                      positive_number(),
                      "Simulated time span (time), > 0.");
    prm.declare_entry(
      "Time step",
      "0",
      Patterns::Double(0.0),
      "Time step dt (time); 0 chooses Safety factor times the "
      "stability bound of the Integrator (leapfrog: 2 / "
      "sqrt(largest eigenvalue of the operator), fourth "
      "order: sqrt(3) times that; with SPH/Stabilization "
      "less), and with a surface load at most Pulse duration "
      "/ 4 (SPH's fourth-order integrator: / 16, and / 32 for the "
      "triangle, whose kinks excite the fastest modes). A given "
      "value above the stability bound or above Pulse "
      "duration / 4 is refused unless Force time step is "
      "true; one that takes more than 1e9 steps is always refused. Both methods shorten the step, if needed, to End time / n "
      "for the smallest whole n that keeps it at most this "
      "value, so that the last step ends exactly at End "
      "time.");
    prm.declare_entry("Safety factor",
                      "0.9",
                      positive_number(1.0),
                      "Fraction of the stability bound used when Time step is "
                      "0, in (0, 1].");
    prm.declare_entry("Force time step",
                      "false",
                      Patterns::Bool(),
                      "Accept a Time step above the stability bound or "
                      "above a quarter of the surface load's Pulse duration "
                      "(for stability experiments).");
    prm.declare_entry(
      "Integrator",
      "auto",
      Patterns::Selection("auto|leapfrog|fourth order"),
      "Time integration of the SPH solver (the FEM reference always uses "
      "leapfrog). leapfrog: central differences, second order, stable for "
      "dt <= 2 / sqrt(lambda_max). fourth order: the same update with the "
      "modified-equation force f + dt^2 / 12 (L f / rho + d^2F/dt^2) (f = L u "
      "+ F, Dablain 1986), fourth order in time for the undamped operator, "
      "two operator applications per step and stable for dt <= 2 sqrt(3) / "
      "sqrt(lambda_max), so about 1.15x the work per simulated time (its "
      "automatic step is also at most Pulse duration / 16, / 32 for the "
      "triangle, so that the load's pulse stays resolved at coarse "
      "spacings); receivers and "
      "energies use v^n to fourth order as well; dashpots and damping layer "
      "are integrated as with leapfrog. auto: "
      "fourth order for Scheme = summation by parts (symmetric, real "
      "spectrum; on the Lamb scene its leapfrog time error is half the total "
      "at spacing 0.0625), leapfrog for the other schemes (the paper's is "
      "the seed's; the consistent scheme's spectrum is not real).");
    prm.leave_subsection();
  }

  void
  TimeParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Time");
    end_time               = prm.get_double("End time");
    time_step              = prm.get_double("Time step");
    safety_factor          = prm.get_double("Safety factor");
    force_time_step        = prm.get_bool("Force time step");
    const std::string name = prm.get("Integrator");
    integrator             = name == "leapfrog"       ? Integrator::leapfrog
                             : name == "fourth order" ? Integrator::fourth_order
                                                      : Integrator::automatic;
    prm.leave_subsection();
  }
} // namespace elastosph
