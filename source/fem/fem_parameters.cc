#include <elastosph/fem/fem_parameters.h>

#include <deal.II/base/parameter_handler.h>

namespace elastosph
{
  void
  FEMParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("FEM");
    prm.declare_entry("Polynomial degree",
                      "2",
                      Patterns::Integer(1, 6),
                      "Degree p of the FE_Q(p)^dim elements with "
                      "Gauss-Lobatto nodes and quadrature (diagonal mass), 1 "
                      "to 6 (the range of the matrix-free operator).");
    prm.declare_entry("Cell size",
                      "0",
                      Patterns::Double(0.0),
                      "Edge length of the (box) cells (length); 0 means the "
                      "SPH particle spacing.");
    prm.leave_subsection();
  }

  void
  FEMParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("FEM");
    polynomial_degree = prm.get_integer("Polynomial degree");
    cell_size         = prm.get_double("Cell size");
    prm.leave_subsection();
  }
} // namespace elastosph
