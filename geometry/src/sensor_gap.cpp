#include "posture/sensor_gap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "posture/distance.hpp"
#include "posture/mesh_io.hpp"
#include "posture/support.hpp"

namespace posture {

namespace {

// Sensors lie on the surface of the convex shape S, so their hull P is inside S and the gap is
// the Hausdorff distance between P and S: max over unit n of h_S(n) − h_P(n), which is also the
// largest distance from a point of S to P, attained at an extreme point of S (a support point).
// Every direction n gives two lower bounds of it: h_S(n) − h_P(n) itself, and, with x = s_S(n)
// and y its nearest point in P, h_S(m) − h_P(m) at m = (x − y)/|x − y| (>= |x − y|). The
// second is smooth where the first has ridges (two sensors tying), so it is the one maximised.
struct GapProbe {
  const ShapeGeometry& g;
  const std::vector<Eigen::Vector3d>& points;
  std::shared_ptr<const TriangleMesh> hull;  // null: the sensors are flat (fewer than 4, coplanar)

  double support_gap(const Eigen::Vector3d& n) const {
    double seen = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : points) seen = std::max(seen, n.dot(p));
    return n.dot(support_local(g, n)) - seen;
  }
  // The better of the two lower bounds from direction n, and the direction that gives it.
  std::pair<double, Eigen::Vector3d> probe(const Eigen::Vector3d& n) const {
    std::pair<double, Eigen::Vector3d> best{support_gap(n), n};
    if (!hull) return best;
    const Eigen::Vector3d x = support_local(g, n);
    Shape point{Sphere{1e-12}, Pose(Eigen::Translation3d(x))};
    Shape poly{ConvexPolyhedron{hull}, Pose::Identity()};
    const DistanceResult r = distance(point, poly, {});
    const Eigen::Vector3d d = x - r.point_b;
    if (r.distance > 0 && d.norm() > 1e-15) {
      const Eigen::Vector3d m = d.normalized();
      if (const double v = support_gap(m); v > best.first) best = {v, m};
    }
    return best;
  }
};

// Two unit vectors orthogonal to n (and to each other).
std::pair<Eigen::Vector3d, Eigen::Vector3d> tangents(const Eigen::Vector3d& n) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = n.cross(a).normalized();
  return {u, n.cross(u)};
}

}  // namespace

SensorGap sensor_gap(const ShapeGeometry& g, const SensorSet& sensors, int directions) {
  SensorGap best;
  if (sensors.points.empty()) return best;
  directions = std::max(directions, 16);
  std::shared_ptr<const TriangleMesh> hull;
  if (sensors.points.size() >= 4) try {
      hull = convex_hull(sensors.points);
    } catch (const std::invalid_argument&) {  // coplanar sensors: the support bound alone
    }
  const GapProbe f{g, sensors.points, hull};
  // Fibonacci sphere: nearly uniform directions, the same ones every call.
  struct Candidate {
    double gap;
    Eigen::Vector3d n;
  };
  std::vector<Candidate> all;
  all.reserve(std::size_t(directions));
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < directions; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / directions, r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Eigen::Vector3d n(r * std::cos(golden * i), r * std::sin(golden * i), z);
    all.push_back({f.support_gap(n), n});
  }
  const std::size_t keep = std::min<std::size_t>(8, all.size());
  std::partial_sort(all.begin(), all.begin() + std::ptrdiff_t(keep), all.end(),
                    [](const Candidate& a, const Candidate& b) { return a.gap > b.gap; });
  // Refine the best few by a pattern search over the probing direction: eight directions round
  // the tangent circle, the step halved when none helps, from the lattice's spacing to 1e-9 rad.
  const double start_step = std::sqrt(4.0 * M_PI / directions);
  best.gap = -std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < keep; ++c) {
    Eigen::Vector3d n = all[c].n;
    auto [value, at] = f.probe(n);
    for (double step = start_step; step > 1e-9;) {
      const auto [u, v] = tangents(n);
      bool moved = false;
      for (int k = 0; k < 8 && !moved; ++k) {
        const double a = 2.0 * M_PI * k / 8;
        const Eigen::Vector3d m = (n + step * (std::cos(a) * u + std::sin(a) * v)).normalized();
        const auto [x, xat] = f.probe(m);
        if (x > value) {
          value = x;
          at = xat;
          n = m;
          moved = true;
        }
      }
      if (!moved) step *= 0.5;
    }
    if (value > best.gap) best = {value, at};
  }
  best.gap = std::max(0.0, best.gap);
  return best;
}

}  // namespace posture
