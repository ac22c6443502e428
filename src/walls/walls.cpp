#include "walls/walls.hpp"

#include <cmath>

namespace grainlab {

double Wall::gap_to_center(const Vec3& x) const {
  if (type == WallType::plane) return dot(x - point, normal);
  const double dx = x.x - axis_x, dy = x.y - axis_y;
  return radius - std::sqrt(dx * dx + dy * dy);
}

void Wall::move(double dt) {
  if (type == WallType::plane) {
    point += (normal_velocity * dt) * normal;
    travel_since_build += std::abs(normal_velocity * dt);
  } else {
    radius += radius_rate * dt;
    travel_since_build += std::abs(radius_rate * dt);
  }
}

}  // namespace grainlab
