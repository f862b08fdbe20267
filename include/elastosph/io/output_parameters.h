#ifndef elastosph_io_output_parameters_h
#define elastosph_io_output_parameters_h

#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace elastosph
{
  /// The `Receivers` section: points where time series are recorded.
  struct ReceiverParameters
  {
    /// Each point has dim coordinates.
    std::vector<std::vector<double>> points;
    /// Output interval of the receiver series (time); 0: every step.
    double interval = 0.02;
    /// End of the error window (time); 0: the first far-boundary reflection.
    double error_window_end = 0.0;
    /// Times at which u of every free-surface point is recorded (SW4's
    /// errInf/solInf measure); empty: none.
    std::vector<double> surface_times;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm, unsigned int dim);
  };

  /// The `Output` section: where and how often results are written.
  struct OutputParameters
  {
    std::string  directory         = "output";
    double       snapshot_interval = 0.0; ///< 0: no snapshots
    unsigned int energy_interval   = 10;  ///< steps; 0: no energy file
    bool         plot              = true;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };
} // namespace elastosph

#endif
