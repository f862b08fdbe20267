#ifndef elastosph_base_before_start_h
#define elastosph_base_before_start_h

#include <cmath>
#include <type_traits>

namespace elastosph
{
  /**
   * The value at @p t of a prescribed function of time, `at(t)`, continued
   * linearly before t = 0 where it is not defined there (sqrt(t), say):
   * f(-s) = 2 f(0) - f(s). The start's u^{-1} and the fourth-order step's
   * second time derivative at t = 0 read a prescribed displacement or
   * traction at t = -dt. @p at returns a number or a deal.II Tensor<1, dim>;
   * a value finite at t < 0 (every component) is kept, otherwise the whole
   * value is continued.
   */
  template <typename Evaluate>
  auto
  continued_before_start(const Evaluate &at, const double t)
  {
    auto       value  = at(t);
    const auto finite = [](const auto &v) {
      using Value = std::decay_t<decltype(v)>;
      if constexpr (std::is_arithmetic_v<Value>)
        return bool(std::isfinite(v));
      else
        {
          for (unsigned int d = 0; d < Value::dimension; ++d)
            if (!std::isfinite(v[d]))
              return false;
          return true;
        }
    };
    if (t < 0 && !finite(value))
      value = 2 * at(0.) - at(-t);
    return value;
  }
} // namespace elastosph

#endif
