#ifndef elastosph_time_time_parameters_h
#define elastosph_time_time_parameters_h

namespace dealii
{
  class ParameterHandler;
}

namespace elastosph
{
  /// Time integration of the SPH solver.
  enum class Integrator
  {
    /// Fourth order for Scheme = summation by parts, leapfrog otherwise.
    automatic,
    /// Central differences (leapfrog), second order, dt <= 2 / sqrt(l_max).
    leapfrog,
    /// Leapfrog with the modified-equation correction of the force, fourth
    /// order, two operator applications per step, dt <= 2 sqrt(3) /
    /// sqrt(l_max).
    fourth_order
  };

  /// The `Time` section: central differences with a step from the operator.
  struct TimeParameters
  {
    double     end_time        = 8.0;
    double     time_step       = 0.0; ///< 0: safety factor times the bound
    double     safety_factor   = 0.9;
    bool       force_time_step = false;
    Integrator integrator      = Integrator::automatic;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };
} // namespace elastosph

#endif
