#include "posture/sensor_margin.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <type_traits>

#include "posture/sensor_gap.hpp"
#include "posture/sensors.hpp"

namespace posture {
namespace {

// What decides a shape's sensors and gap: its type, its dimensions (a mesh or hull: its
// vertices, bit for bit) and the spacing.
std::vector<double> geometry_key(const ShapeGeometry& g, double spacing) {
  std::vector<double> key{double(g.index()), spacing};
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Sphere>) key.push_back(s.radius);
        else if constexpr (std::is_same_v<T, Cylinder> || std::is_same_v<T, Capsule>) key.insert(key.end(), {s.radius, s.length});
        else if constexpr (std::is_same_v<T, EllipticalCylinder>) key.insert(key.end(), {s.radius_x, s.radius_y, s.length});
        else if constexpr (std::is_same_v<T, Box>) key.insert(key.end(), {s.size.x(), s.size.y(), s.size.z()});
        else {
          const TriangleMesh* m = nullptr;
          if constexpr (std::is_same_v<T, ConvexPolyhedron>) m = s.hull.get();
          else m = s.mesh.get();
          if (m) {
            for (const Eigen::Vector3d& v : m->vertices) key.insert(key.end(), {v.x(), v.y(), v.z()});
            for (const auto& t : m->triangles) key.insert(key.end(), {double(t[0]), double(t[1]), double(t[2])});
          }
        }
      },
      g);
  return key;
}

}  // namespace

std::vector<double> segment_sensor_gaps(const Figure& figure, double spacing) {
  static std::mutex mutex;
  static std::map<std::vector<double>, double> cache;
  std::vector<double> gaps(std::size_t(figure.segment_count()), 0.0);
  for (int s = 0; s < figure.segment_count(); ++s)
    for (const Shape& shape : figure.segments[std::size_t(s)].shapes) {
      const std::vector<double> key = geometry_key(shape.geometry, spacing);
      double gap = 0.0;
      {
        const std::lock_guard<std::mutex> lock(mutex);
        const auto it = cache.find(key);
        if (it != cache.end()) {
          gap = it->second;
        } else {
          gap = sensor_gap(shape.geometry, place_sensors(shape.geometry, spacing)).gap;
          cache.emplace(key, gap);
        }
      }
      gaps[std::size_t(s)] = std::max(gaps[std::size_t(s)], gap);
    }
  return gaps;
}

}  // namespace posture
