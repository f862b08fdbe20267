// The protection of doc/stability.md: refuse or warn about SPH settings
// that the stability map finds unstable. Each rule names the cause and the
// measured rate so the user can judge; the numbers are those of the map
// (scripts/stability_map.sh quick, doc/stability.md section 4).
#include <elastosph/analysis/stability_guard.h>
#include <elastosph/base/text.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/kernel.h>
#include <elastosph/sph/sph_parameters.h>

#include <algorithm>
#include <cmath>
#include <ostream>

namespace elastosph
{
  void
  check_sph_stability(const Scene                     &scene,
                      const std::vector<BoundaryKind> &face_kinds,
                      std::ostream                    &out)
  {
    const auto &sph = scene.sph;
    // The weak form's and the summation-by-parts operators are symmetric
    // and negative semidefinite at any h and Poisson ratio (doc/theory.md):
    // the very weak form's rules do not apply to them.
    if (sph.scheme == Scheme::weak_form ||
        sph.scheme == Scheme::summation_by_parts)
      return;
    // The fourth-order step's bound 2 sqrt(3) / sqrt(lambda_max) holds for
    // a real spectrum; these schemes' spectra are not real (their
    // lambda_max is the power iteration's |lambda|), which is why auto
    // picks leapfrog for them.
    if (scene.time.integrator == Integrator::fourth_order &&
        !sph.allow_unstable)
      scene.fail("Time",
                 "Integrator",
                 std::string("fourth order with Scheme = ") +
                   (sph.scheme == Scheme::paper ? "paper" : "consistent") +
                   ": its stable step 2 sqrt(3) / sqrt(lambda_max) needs a "
                   "real spectrum, and this scheme's operator is not "
                   "symmetric (doc/stability.md). Use leapfrog or auto, or "
                   "set SPH/Allow unstable settings = true.");
    const double ratio = sph.h() / sph.particle_spacing;
    // A support that does not reach the nearest lattice neighbour leaves
    // every kernel sum with the particle alone: no stiffness, receivers
    // reading zero.
    if (const double R = Kernel<3>(sph.kernel, sph.h()).support_radius();
        R <= sph.particle_spacing * (1 + 1e-12))
      scene.fail("SPH",
                 "Smoothing length",
                 format_number(sph.h()) + ": the " + to_string(sph.kernel) +
                   " kernel's support radius " + format_number(R) +
                   " does not reach the nearest particle (Particle spacing " +
                   format_number(sph.particle_spacing) +
                   "), so the kernel sums have no neighbours. Use a "
                   "Smoothing length with a support radius above the "
                   "spacing (h = spacing is the paper's choice).");
    // The consistent scheme's quadratic moments need the diagonal
    // neighbours (its moment matrix is singular without them).
    if (const double R = Kernel<3>(sph.kernel, sph.h()).support_radius();
        sph.scheme == Scheme::consistent &&
        R <= std::sqrt(2.0) * sph.particle_spacing * (1 + 1e-12))
      scene.fail("SPH",
                 "Smoothing length",
                 format_number(sph.h()) + ": with Scheme = consistent the " +
                   to_string(sph.kernel) + " kernel's support radius " +
                   format_number(R) +
                   " must reach the diagonal neighbours (sqrt(2) x Particle "
                   "spacing = " +
                   format_number(std::sqrt(2.0) * sph.particle_spacing) +
                   "): fewer stencil points than quadratic monomials.");
    const bool spline = sph.kernel == KernelType::cubic_spline ||
                        sph.kernel == KernelType::quintic_spline;

    // Interior symbol: indefinite, so growing at any time step and with any
    // boundary.
    if (spline && ratio >= 1.5 - 1e-12 && !sph.allow_unstable)
      scene.fail("SPH",
                 "Smoothing length",
                 format_number(sph.h()) + " is " + format_number(ratio) +
                   " particle spacings; with the " + to_string(sph.kernel) +
                   " kernel the interior operator has growing modes "
                   "from h/spacing = 1.5 on (indefinite lattice symbol, "
                   "doc/stability.md). Use h/spacing < 1.5, a Wendland "
                   "kernel, or set Allow unstable settings = true.");

    // Paper scheme, quintic spline (h/s < 1.5, the rest is refused above):
    // on the Lamb box (top free, the rest transmitting) its boundary rows
    // grow at every Poisson ratio and h/s with the real stepping at 0.5 and
    // 0.95 of the bound, where the cubic spline and the Wendland kernels
    // decay (2D map, s = 0.5: rate 0.04-0.12 per unit time, 2-7 growing
    // modes of the box spectrum; cubic: 0).
    if (sph.scheme == Scheme::paper &&
        sph.kernel == KernelType::quintic_spline && !sph.allow_unstable)
      scene.fail("SPH",
                 "Kernel",
                 "quintic spline with Scheme = paper: its boundary terms "
                 "have growing modes also with transmitting faces, at any "
                 "time step (stability map, doc/stability.md: growth rate "
                 "0.04-0.12 per unit time at spacing 0.5, i.e. about "
                 "0.02-0.06 c_s / spacing, where the cubic spline and the "
                 "Wendland kernels decay). Use the cubic spline or a "
                 "Wendland kernel, or set Allow unstable settings = true.");

    // Spline kernel, nearly incompressible: at nu = 0.49 the 3D lattice
    // symbol is indefinite in both schemes (cubic, h = s, spacing 0.5:
    // paper 200 growing modes, rate 3.78; consistent 528, rate 5.15) and
    // the Lamb box grows at any step (paper: 3D 1.2-1.6, 2D 0.45-0.5); the
    // paper scheme at nu = 0.45 (2D) still decays. The Wendland kernels
    // decay on the paper's 2D Lamb box at nu = 0.49.
    const double nu = scene.material.poisson_ratio();
    if (spline && nu > 0.45 + 1e-12 && !sph.allow_unstable)
      scene.fail("Material",
                 "Lame lambda",
                 "Poisson ratio " + format_number(nu) + " with the " +
                   to_string(sph.kernel) +
                   " kernel: growing modes at any time step (stability "
                   "map, doc/stability.md, spacing 0.5, h = spacing: at "
                   "nu = 0.49 the 3D interior symbol is indefinite, growth "
                   "rate 3.78 (paper) / 5.15 (consistent), and the paper's "
                   "Lamb box grows at 1.2-1.6 per unit time in 3D, 0.45-0.5 "
                   "in 2D; the paper scheme is stable up to nu = 0.45). Use "
                   "nu <= 0.45, a Wendland kernel, or set SPH / Allow "
                   "unstable settings = true.");

    // Paper scheme without the filter: nothing damps the boundary modes.
    if (sph.scheme == Scheme::paper && sph.filter_coefficient == 0)
      out << "  Warning: Scheme = paper with Filter coefficient = 0: nothing "
             "damps the boundary modes (stability map, doc/stability.md, "
             "spacing 0.5: the Lamb box grows at 0.5-0.95 of the bound at "
             "nu = 0, rate 0.08-0.14, and at h/spacing >= 1.5, rate "
             "0.02-0.11; a free box at 0.4-0.6); the paper's 0.1 damps them "
             "on the Lamb box.\n";

    // Consistent scheme: its non-symmetric boundary closure has real
    // positive eigenvalues at edges and corners in 3D (doc/stability.md).
    if (sph.scheme == Scheme::consistent && scene.dimension == 3)
      out << "  Warning: Scheme = consistent has growing boundary modes at "
             "edges and corners in 3D (stability map, doc/stability.md: the "
             "Lamb box grows at about 1.1 per unit time at spacing 0.5, "
             "about 0.3 c_p / spacing, from round-off); a load or receiver "
             "at or near an edge or corner excites them at once (a 3D box "
             "with a traction near its edges, spacing 0.0625: corner u_x "
             "-1.09 against the FEM's -0.032 by t = 1, strain energy "
             "negative), and the blow-up check (1000x) does not stop that. "
             "Scheme = weak form is stable at any setting.\n";

    // The free box's modes: with dashpots on the other faces (the Lamb
    // box) the map finds the paper scheme with its filter decaying, so the
    // warning is for boxes that are free all round, where it was measured.
    const bool all_free =
      !face_kinds.empty() &&
      std::all_of(face_kinds.begin(), face_kinds.end(), [](const auto kind) {
        return kind == BoundaryKind::free;
      });
    if (all_free)
      out << "  Warning: a body free on every face has growing boundary "
             "modes with Scheme = paper and consistent (doc/stability.md: "
             "rate about 0.5 c_s / spacing on small free boxes); a load near "
             "an edge or corner excites them within one transit (2D box, "
             "consistent, point force at a corner: total energy 14 against "
             "a load work of 0.22 by t = 4), and long runs may be stopped by "
             "the blow-up check. Scheme = weak form (and on a box "
             "summation by parts) has none.\n";
  }
} // namespace elastosph
