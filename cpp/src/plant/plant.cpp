#include <vpflip/plant/plant.hpp>

#include <cmath>

namespace vpflip::plant {

double unwrap_angle(double angle, double reference) {
  return angle + 2.0 * M_PI * std::round((reference - angle) / (2.0 * M_PI));
}

}  // namespace vpflip::plant
