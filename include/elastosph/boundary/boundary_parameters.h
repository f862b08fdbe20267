#ifndef elastosph_boundary_boundary_parameters_h
#define elastosph_boundary_boundary_parameters_h

#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace elastosph
{
  /// What a boundary id does.
  enum class BoundaryKind
  {
    free,
    fixed,
    transmitting
  };

  /**
   * The `Boundary conditions` section: each boundary id is free (zero
   * traction, the default for ids not listed), fixed (Dirichlet, given
   * displacement) or transmitting (Lysmer-Kuhlemeyer dashpots). Tractions
   * (the `Surface load` and `Traction` sections) act on free ids. An
   * optional damping layer (boundary/damping_layer.h) lies in front of the
   * transmitting faces.
   */
  struct BoundaryParameters
  {
    std::vector<unsigned int> free_ids;
    std::vector<unsigned int> fixed_ids;
    std::vector<unsigned int> transmitting_ids;
    std::string               fixed_displacement; ///< muparser, dim comps
    /// Thickness L of the damping layer (length); 0: no layer.
    double damping_layer_width = 0;
    /// a in d_max = a c_p / L (dimensionless).
    double damping_layer_strength = 6;
    /// p in d(x) = d_max xi^p.
    double damping_layer_power = 2;

    /// The kind of @p id (free when not listed).
    BoundaryKind
    kind(unsigned int id) const;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /**
   * The `Surface load` section: the Lamb load, a vertical traction
   * (0, 0, -A f(t)) (2D: (0, -A f(t))) pushing into the body on the square
   * |x - c| <= l of one boundary face, or a point force when l = 0.
   */
  struct SurfaceLoadParameters
  {
    int                 boundary_id = 5; ///< -1: no surface load
    std::vector<double> center;
    double              half_width     = 0.5;
    double              amplitude      = 1.0;
    std::string         time_function  = "triangle";
    double              pulse_duration = 2.0;

    bool
    active() const
    {
      return boundary_id >= 0 && amplitude != 0.0;
    }

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm, unsigned int dim);
  };

  /**
   * The `Traction` section: a general traction T(x, t) on boundary ids, as
   * a muparser expression with variables x, y[, z], t.
   */
  struct TractionParameters
  {
    std::vector<unsigned int> boundary_ids;
    std::string               expression;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// Parse "0, 1, 4" into ids; throws InputError naming @p entry.
  std::vector<unsigned int>
  parse_boundary_ids(const std::string &text, const std::string &entry);
} // namespace elastosph

#endif
