#include <elastosph/base/material.h>
#include <elastosph/base/text.h>

#include <deal.II/base/parameter_handler.h>

#include <cmath>

namespace elastosph
{
  double
  Material::p_wave_speed() const
  {
    return std::sqrt((lame_lambda + 2.0 * lame_mu) / density);
  }

  double
  Material::s_wave_speed() const
  {
    return std::sqrt(lame_mu / density);
  }

  double
  Material::poisson_ratio() const
  {
    return lame_lambda / (2.0 * (lame_lambda + lame_mu));
  }

  void
  Material::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Double;
    prm.enter_subsection("Material");
    prm.declare_entry("Density",
                      "1",
                      elastosph::positive_number(),
                      "Mass density rho (mass / length^3), > 0.");
    prm.declare_entry("Lame lambda",
                      "1",
                      Double(0.0),
                      "First Lame parameter lambda (stress), >= 0 (Poisson "
                      "ratio between 0 and 1/2).");
    prm.declare_entry("Lame mu",
                      "1",
                      elastosph::positive_number(),
                      "Shear modulus mu (stress), > 0.");
    prm.leave_subsection();
  }

  void
  Material::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Material");
    density     = prm.get_double("Density");
    lame_lambda = prm.get_double("Lame lambda");
    lame_mu     = prm.get_double("Lame mu");
    prm.leave_subsection();
  }
} // namespace elastosph
