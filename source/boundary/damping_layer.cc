#include <elastosph/boundary/damping_layer.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/scene/scene.h>

#include <algorithm>
#include <cmath>

namespace elastosph
{
  template <int dim>
  DampingLayer<dim>::DampingLayer(const Scene &scene, const Domain<dim> &domain)
  {
    const auto &bc = scene.boundary;
    // Scene::parse_parameters has checked a box, transmitting ids and a
    // width that leaves an undamped interior.
    if (!(bc.damping_layer_width > 0) || !domain.is_box())
      return;
    width = bc.damping_layer_width;
    power = bc.damping_layer_power;
    d_max = bc.damping_layer_strength * scene.material.p_wave_speed() / width;
    // Box ids: 2 k / 2 k + 1 at the lower / upper end of axis k.
    for (const unsigned int id : bc.transmitting_ids)
      if (id < 2 * dim)
        faces.push_back(
          {id / 2, id % 2 ? domain.upper()[id / 2] : domain.lower()[id / 2]});
  }

  template <int dim>
  double
  DampingLayer<dim>::coefficient(const dealii::Point<dim> &x) const
  {
    // The nearest face sets xi: along an edge the profile stays that of one
    // face (no doubling in the corner region).
    double xi = 0;
    for (const auto &face : faces)
      xi = std::max(xi, 1.0 - std::abs(x[face.axis] - face.position) / width);
    return xi > 0 ? d_max * std::pow(xi, power) : 0.0;
  }

  template class DampingLayer<2>;
  template class DampingLayer<3>;
} // namespace elastosph
