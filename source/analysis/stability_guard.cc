// The protection of doc/stability.md: refuse or warn about SPH settings
// that the stability map finds unstable. Each rule names the cause and the
// measured rate so the user can judge; the numbers are those of the map
// (scripts/stability_map.sh quick, doc/stability.md section 4).
#include <elastosph/analysis/stability_guard.h>
#include <elastosph/base/text.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/kernel.h>

#include <algorithm>
#include <ostream>

namespace elastosph
{
  void
  check_sph_stability(const Scene                     &scene,
                      const std::vector<BoundaryKind> &face_kinds,
                      std::ostream                    &out)
  {
    const auto  &sph    = scene.sph;
    const double ratio  = sph.h() / sph.particle_spacing;
    const bool   spline = sph.kernel == KernelType::cubic_spline ||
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

    const bool free_face =
      std::count(face_kinds.begin(), face_kinds.end(), BoundaryKind::free) > 0;
    if (free_face)
      out << "  Warning: free faces have growing boundary modes in both "
             "SPH schemes (doc/stability.md: rate about 0.5 c_s / "
             "spacing on small free boxes); long runs may be stopped by "
             "the blow-up check.\n";
  }
} // namespace elastosph
