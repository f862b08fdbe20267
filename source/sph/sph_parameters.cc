#include <elastosph/base/exceptions.h>
#include <elastosph/base/text.h>
#include <elastosph/sph/sph_parameters.h>

#include <deal.II/base/parameter_handler.h>

#include <cstdlib>
#include <stdexcept>

namespace elastosph
{
  std::string
  to_string(const KernelType kernel)
  {
    switch (kernel)
      {
        case KernelType::cubic_spline:
          return "cubic spline";
        case KernelType::quintic_spline:
          return "quintic spline";
        case KernelType::wendland_c2:
          return "wendland c2";
        case KernelType::wendland_c4:
          return "wendland c4";
      }
    return "";
  }

  KernelType
  kernel_type_from_string(const std::string &name)
  {
    for (const auto k : {KernelType::cubic_spline,
                         KernelType::quintic_spline,
                         KernelType::wendland_c2,
                         KernelType::wendland_c4})
      if (to_string(k) == name)
        return k;
    throw std::invalid_argument("Unknown kernel '" + name +
                                "'; allowed: cubic spline, quintic spline, "
                                "wendland c2, wendland c4.");
  }

  void
  SPHParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("SPH");
    prm.declare_entry(
      "Scheme",
      "summation by parts",
      Patterns::Selection("summation by parts|consistent|paper|weak form"),
      "summation by parts (the default): the energy form with the (3,6) "
      "or (2,4) summation-by-parts gradient along the lattice lines "
      "(Summation by parts order) and its diagonal norm as particle volumes "
      "and face weights; symmetric and negative semidefinite (no growing "
      "mode, no filter needed), exact for quadratic displacements at every "
      "particle, sixth- (fourth-) order interior dispersion with the "
      "narrow-stencil correction, nodal dashpots and nodal loads whose "
      "moments are exact to degree 5 (doc/theory.md, section 4). Needs a "
      "box lattice (Shape = box, Particle jitter = 0, at least 14 (order "
      "4: 8) spacings per side); Smoothing length and Kernel do not enter "
      "its operator, only the spreading of a point load (Half width = 0) "
      "and the Shepard average of a receiver whose moving least squares "
      "stencil is singular. "
      "paper: exactly the seed paper's scheme (Shepard volumes and areas "
      "with the FV/FA corrections, kernel correction of boundary particles, "
      "virtual particles, traction at the particle, filter 0.1, "
      "deconvolution); the entries Volume correction, Area correction, "
      "Kernel correction, Virtual layers, Traction quadrature and Area rule "
      "select its ablations. consistent: the quadratic-exact very weak "
      "form (sessions 1-2), every row corrected to be exact for quadratic "
      "displacements, boundary rows included, with lumped volumes, exact "
      "face areas and the traction quadrature of eq. (16) (doc/theory.md); "
      "the ablation entries must then "
      "stay at their defaults. weak form: the classic weak-form SPH baseline "
      "(strain from a corrected kernel-gradient sum, stress by Hooke's law, "
      "force as the adjoint divergence sum; symmetric and stable, traction-"
      "free surface), matrix-free; it uses the lumped volumes, exact face "
      "areas and the nodal load A_p T_p / V_b, so the ablation entries must "
      "stay at their defaults (no Shepard volumes or FV/FA corrections, no "
      "virtual particles: the gradient correction is exact for linear "
      "fields without them; no kernel correction alpha: it would break the "
      "symmetry).");
    prm.declare_entry(
      "Summation by parts order",
      "6",
      Patterns::Selection("4|6"),
      "Interior order of Scheme = summation by parts: 6, the (3,6) operator "
      "(sixth-order interior, closures 6 points deep, see Summation by "
      "parts closure; needs at least 14 spacings per side), or 4, the (2,4) "
      "operator (fourth-order interior, closures exact for quadratics 4 "
      "points deep, at least 8 spacings per side; for small boxes). Both "
      "are symmetric, semidefinite and exact for quadratic displacements; "
      "on the Lamb scene order 6 is 2.9x / 8.3x more accurate at spacing "
      "0.125 for 1.06x the run time, 1.24x at 0.0625 "
      "(doc/benchmarks/lamb_3d.md). Other schemes ignore it.");
    prm.declare_entry(
      "Summation by parts closure",
      "optimised",
      Patterns::Selection("optimised|highest order"),
      "Boundary closure of Summation by parts order = 6 at the free face "
      "that carries the Surface load (at every free face when there is "
      "none); the other faces take the highest-order closure (it reflects "
      "less at the dashpots, and at coarse spacings it is more accurate "
      "across an unloaded free face), and order 4 has one closure. "
      "optimised: closure rows exact for quadratics "
      "whose five free parameters minimise the phase error of the discrete "
      "Rayleigh wave (+1.3 % at 4, +0.20 % at 6 particles per wavelength; "
      "1D spectral radius 5 % larger); highest order: closure rows exact "
      "for cubics with Strand's norm (+2.0 %, +0.49 %). On the Lamb scene "
      "at spacing 0.125 the optimised closure lowers the v_z errors at the "
      "load centre and six surface points 1.3-3.7x (doc/theory.md, "
      "section 4).");
    prm.declare_entry("Particle spacing",
                      "0.5",
                      positive_number(),
                      "Lattice spacing of the particles (length), > 0. For a "
                      "box it must divide every side length. On a Gmsh mesh "
                      "the particles are the vertices of the mesh refined "
                      "until no edge is longer than this; their spacing is "
                      "the longest edge then (--validate prints it).");
    prm.declare_entry("Smoothing length",
                      "0",
                      Patterns::Double(0.0),
                      "Absolute smoothing length h (length); 0 means h = "
                      "Particle spacing (the paper's choice; on a Gmsh mesh "
                      "the particles' own spacing, which --validate prints). "
                      "The support radius is 2h (cubic spline, Wendland) or "
                      "3h (quintic).");
    prm.declare_entry("Kernel",
                      "cubic spline",
                      Patterns::Selection(
                        "cubic spline|quintic spline|wendland c2|wendland c4"),
                      "Smoothing kernel W; cubic spline is the paper's "
                      "eq. (38).");
    prm.declare_entry(
      "Filter coefficient",
      "auto",
      Patterns::Anything(),
      "alpha_f of the conservative smoothing (eq. 33) applied "
      "after each step, in [0, 1]; 0 switches the pass off; "
      "auto: the scheme's default (paper 0.1; summation by parts 0: it is "
      "stable by construction; consistent 0; weak form 0: "
      "its operator is stable without it, and on the Lamb scene the filter "
      "changes the errors by a few per cent either way while dissipating a "
      "quarter of the energy by t = 8, doc/theory.md). 0.5 over-smooths.");
    prm.declare_entry("Filter field",
                      "velocity",
                      Patterns::Selection("velocity|displacement"),
                      "Field the conservative smoothing acts on.");
    prm.declare_entry("Deconvolution",
                      "auto",
                      Patterns::Selection("auto|true|false"),
                      "Sharpen receiver output and snapshots by one "
                      "deconvolution step (eq. 35). Never applied to the "
                      "state; raw values are written too. auto: the scheme's "
                      "default (paper true; the other schemes false: "
                      "their particle values are point values, not kernel "
                      "averages, and true is refused for them).");
    prm.declare_entry("Volume correction",
                      "true",
                      Patterns::Bool(),
                      "Multiply the Shepard volume of boundary particles by "
                      "the fraction FV of their support inside the domain "
                      "(eq. 24-25).");
    prm.declare_entry("Area correction",
                      "true",
                      Patterns::Bool(),
                      "Multiply the statistical area of boundary particles by "
                      "the fraction FA of their surface support on the "
                      "boundary (eq. 26-27).");
    prm.declare_entry("Kernel correction",
                      "true",
                      Patterns::Bool(),
                      "Scale the kernel of boundary particles by alpha = 1 / "
                      "sum_b W_ab V_b (eq. 28-29).");
    prm.declare_entry("Virtual layers",
                      "2",
                      Patterns::Integer(0, 4),
                      "Layers of virtual particles outside the boundary at "
                      "the particle spacing (the paper: 2). They complete the "
                      "kernel support in the Shepard volume sums only; they "
                      "carry no displacement.");
    prm.declare_entry("Traction quadrature",
                      "particle",
                      Patterns::Selection("particle|neighbour"),
                      "particle: T(x_a) sum_b W_ab A_b (the paper's eq. 19); "
                      "neighbour: sum_b W_ab A_b T(x_b).");
    prm.declare_entry(
      "Allow unstable settings",
      "false",
      Patterns::Bool(),
      "Run settings that the stability analysis finds unstable in the "
      "interior (cubic or quintic spline with Smoothing length >= 1.5 "
      "Particle spacing: the lattice symbol is indefinite, doc/stability.md; "
      "the paper's scheme with the quintic spline; spline kernels above "
      "Poisson ratio 0.45; Integrator = fourth order with Scheme = paper or "
      "consistent, whose spectra are not real), for stability experiments; "
      "otherwise they are refused. Not needed for Scheme = weak form or "
      "summation by parts, whose operators are semidefinite at every h.");
    prm.declare_entry("Stabilization",
                      "0",
                      Patterns::Double(0.0, 10.0),
                      "beta of the consistent scheme's damping by the MLS "
                      "residual: rho u_tt = L u + beta (c_p / h) rho R u_t, "
                      "(R v)_a = sum_b phi_ab v_b - v_a, zero for quadratic "
                      "fields, so the scheme stays consistent (doc/theory.md). "
                      "0: off. Measured on 7^dim boxes at s = h = 0.5: 0.3 "
                      "removes every growing mode of the damped spectrum in "
                      "2D (free and Lamb boxes), but its explicit damping, "
                      "lagged by half a step, leaves the steps growing "
                      "slowly (a free 7^2 box: 0.001-0.003 per unit time; "
                      "the 2D default box, 15^2 particles, fails at t = "
                      "66 / 128 with 0.3 / 3); it does not remove the static "
                      "edge/corner modes of 3D boxes. Scheme = consistent "
                      "only. The "
                      "damping is explicit, so it shortens the time step: "
                      "with leapfrog a mode of frequency omega and damping "
                      "rate mu needs dt^2 omega^2 + 2 dt mu <= 4, and the "
                      "bound takes mu from the row sums of |R| (2D box at "
                      "s = h = 0.5: 0.214 at beta = 1, 0.119 at beta = 3, "
                      "against 0.305 undamped).");
    prm.declare_entry("Area rule",
                      "shepard",
                      Patterns::Selection("shepard|geometric"),
                      "shepard: statistical area (eq. 20/27); geometric: the "
                      "particle's exact share of the boundary faces.");
    prm.leave_subsection();
  }

  void
  SPHParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("SPH");
    const std::string scheme_name = prm.get("Scheme");
    scheme                        = scheme_name == "paper"       ? Scheme::paper
                                    : scheme_name == "weak form" ? Scheme::weak_form
                                    : scheme_name == "consistent" ? Scheme::consistent
                                                                  : Scheme::summation_by_parts;
    sbp_order                     = prm.get_integer("Summation by parts order");
    sbp_closure      = prm.get("Summation by parts closure") == "optimised"
                         ? SBPClosure::optimised
                         : SBPClosure::highest_order;
    particle_spacing = prm.get_double("Particle spacing");
    smoothing_length = prm.get_double("Smoothing length");
    kernel           = kernel_type_from_string(prm.get("Kernel"));
    const std::string filter = prm.get("Filter coefficient");
    if (filter == "auto")
      filter_coefficient = scheme == Scheme::paper ? 0.1 : 0.0;
    else
      {
        char *end          = nullptr;
        filter_coefficient = std::strtod(filter.c_str(), &end);
        if (end == filter.c_str() || *end != '\0' ||
            !(filter_coefficient >= 0 && filter_coefficient <= 1))
          throw InputError("Entry 'Filter coefficient': '" + filter +
                           "' is not allowed; use a number in [0, 1] or "
                           "auto.");
      }
    filter_field             = prm.get("Filter field") == "velocity"
                                 ? FilterField::velocity
                                 : FilterField::displacement;
    const std::string deconv = prm.get("Deconvolution");
    deconvolution =
      deconv == "auto" ? scheme == Scheme::paper : deconv == "true";
    volume_correction   = prm.get_bool("Volume correction");
    area_correction     = prm.get_bool("Area correction");
    kernel_correction   = prm.get_bool("Kernel correction");
    virtual_layers      = prm.get_integer("Virtual layers");
    traction_quadrature = prm.get("Traction quadrature") == "particle"
                            ? TractionQuadrature::particle
                            : TractionQuadrature::neighbour;
    area_rule           = prm.get("Area rule") == "shepard" ? AreaRule::shepard
                                                            : AreaRule::geometric;
    allow_unstable      = prm.get_bool("Allow unstable settings");
    stabilization       = prm.get_double("Stabilization");
    if (scheme != Scheme::paper)
      {
        // The consistent scheme's and the weak form's own quadrature
        // (doc/theory.md).
        volume_correction   = false;
        area_correction     = false;
        kernel_correction   = false;
        virtual_layers      = 0;
        traction_quadrature = scheme == Scheme::consistent
                                ? TractionQuadrature::neighbour
                                : TractionQuadrature::nodal;
        area_rule           = AreaRule::geometric;
      }
    prm.leave_subsection();
  }
} // namespace elastosph
