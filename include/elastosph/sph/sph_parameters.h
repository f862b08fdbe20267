#ifndef elastosph_sph_sph_parameters_h
#define elastosph_sph_sph_parameters_h

#include <elastosph/sph/sbp_derivative.h>

#include <string>

namespace dealii
{
  class ParameterHandler;
}

namespace elastosph
{
  /// Smoothing kernels (method.md section 8 and the usual SPH literature).
  enum class KernelType
  {
    cubic_spline,
    quintic_spline,
    wendland_c2,
    wendland_c4
  };

  /// The discretisation as a whole.
  enum class Scheme
  {
    /// Exactly the seed paper's scheme (method.md sections 2-7).
    paper,
    /// Moment-corrected very weak form: quadratic-exact rows, boundary
    /// rows included (doc/theory.md).
    consistent,
    /// The classic weak form (double kernel estimate) with corrected
    /// kernel gradients, the baseline (doc/theory.md, "The weak form").
    weak_form,
    /// The default: energy form with the (2,4) summation-by-parts gradient
    /// on the box lattice, symmetric and quadratic-exact (doc/theory.md,
    /// section 4).
    summation_by_parts
  };

  /// Which field the conservative smoothing (eq. 33) acts on.
  enum class FilterField
  {
    velocity,
    displacement
  };

  /// Where the traction of eq. (16) is evaluated.
  enum class TractionQuadrature
  {
    /// sum_b W_ab A_b T(x_b): the natural quadrature of eq. (16).
    neighbour,
    /// T(x_a) sum_b W_ab A_b: the paper's eq. (19).
    particle,
    /// sum_{patches p of a} A_p T_p / V_a: the weak form's and the
    /// summation-by-parts scheme's own load (the nodal quadrature of the
    /// virtual work of the traction); not selectable, those schemes set it.
    nodal
  };

  /// How boundary particles get their surface area.
  enum class AreaRule
  {
    /// Statistical area A_a = FA_a / sum_b S W_ab (eq. 20, 27).
    shepard,
    /// The exact area of the particle's share of the boundary faces.
    geometric
  };

  std::string
  to_string(KernelType kernel);
  KernelType
  kernel_type_from_string(const std::string &name);

  /**
   * The `SPH` section: discretisation, corrections and filters of the
   * very-weak-form SPH solver.
   */
  struct SPHParameters
  {
    Scheme scheme = Scheme::summation_by_parts;
    /// Interior order of the summation-by-parts operator (4 or 6).
    unsigned int sbp_order = 6;
    /// Closure of the order-6 operator.
    SBPClosure         sbp_closure         = SBPClosure::optimised;
    double             particle_spacing    = 0.5;
    double             smoothing_length    = 0.0; ///< 0: equal to spacing
    KernelType         kernel              = KernelType::cubic_spline;
    double             filter_coefficient  = 0.1;
    FilterField        filter_field        = FilterField::velocity;
    bool               deconvolution       = true;
    bool               volume_correction   = true;
    bool               area_correction     = true;
    bool               kernel_correction   = true;
    unsigned int       virtual_layers      = 2;
    TractionQuadrature traction_quadrature = TractionQuadrature::particle;
    AreaRule           area_rule           = AreaRule::shepard;
    bool               allow_unstable      = false;
    /// beta of the MLS-residual damping (consistent scheme); 0: off.
    double stabilization = 0.0;

    /// Does a run apply kernel smoothing (the filter or the deconvolution)?
    bool
    smooths() const
    {
      return filter_coefficient > 0 || deconvolution;
    }

    /// The smoothing length h actually used.
    double
    h() const
    {
      return smoothing_length > 0 ? smoothing_length : particle_spacing;
    }

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };
} // namespace elastosph

#endif
