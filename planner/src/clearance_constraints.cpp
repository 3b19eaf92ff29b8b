#include "posture/clearance_constraints.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>

namespace posture {
namespace {

// Points of a shape, in the shape's local frame, with the radius each carries (the constraint
// keeps the point at least that far inside the free side).
struct Held {
  Eigen::Vector3d local;
  double radius = 0.0;
};

void rim(double rx, double ry, double half, std::vector<Held>& out) {
  for (int end = -1; end <= 1; end += 2)
    for (int k = 0; k < 8; ++k) {
      const double a = k * std::numbers::pi / 4.0;
      out.push_back({Eigen::Vector3d(rx * std::cos(a), ry * std::sin(a), end * half), 0.0});
    }
}

void held_points(const ShapeGeometry& g, std::vector<Held>& out) {
  out.clear();
  if (const auto* s = std::get_if<Sphere>(&g)) {
    out.push_back({Eigen::Vector3d::Zero(), s->radius});
  } else if (const auto* c = std::get_if<Capsule>(&g)) {
    out.push_back({Eigen::Vector3d(0, 0, -0.5 * c->length), c->radius});
    out.push_back({Eigen::Vector3d(0, 0, 0.5 * c->length), c->radius});
  } else if (const auto* y = std::get_if<Cylinder>(&g)) {
    rim(y->radius, y->radius, 0.5 * y->length, out);
  } else if (const auto* e = std::get_if<EllipticalCylinder>(&g)) {
    rim(e->radius_x, e->radius_y, 0.5 * e->length, out);
  } else if (const auto* b = std::get_if<Box>(&g)) {
    for (int i = 0; i < 8; ++i)
      out.push_back({0.5 * Eigen::Vector3d((i & 1) ? b->size.x() : -b->size.x(), (i & 2) ? b->size.y() : -b->size.y(),
                                           (i & 4) ? b->size.z() : -b->size.z()),
                     0.0});
  }
}

// Planes keeping body part `part` (its witness `witness`, world) on the + side of the plane (p0, n).
void hold_part(const NearPart& part, const Eigen::Vector3d& witness, const Eigen::Vector3d& p0, const Eigen::Vector3d& n,
               const ClearanceConstraintOptions& o, const char* name, std::vector<Held>& scratch,
               std::vector<IkConstraint>& out, int& added) {
  const Pose segment_inverse = part.segment_pose.inverse();
  auto push = [&](const Eigen::Vector3d& world_point, double radius) {
    IkConstraint k;
    k.type = IkConstraint::Type::PointToPlane;
    k.name = name;
    k.point = {part.segment, segment_inverse * world_point};
    k.target = p0 + radius * n;
    k.normal = n;
    k.one_sided = true;
    k.weight = o.weight;
    k.priority = o.priority;
    out.push_back(std::move(k));
    ++added;
  };
  push(witness, 0.0);
  const Shape& s = part.shape;
  held_points(s.geometry, scratch);
  if (scratch.empty()) return;
  double nearest = std::numeric_limits<double>::infinity();
  for (const Held& h : scratch) nearest = std::min(nearest, n.dot(s.pose * h.local - p0) - h.radius);
  for (const Held& h : scratch) {
    const Eigen::Vector3d w = s.pose * h.local;
    if (n.dot(w - p0) - h.radius <= nearest + o.span) push(w, h.radius);
  }
}

}  // namespace

namespace {

// The planes of one near pair (none when it is a floor pair or not closer than the activation).
int pair_planes(const NearPair& t, const ClearanceConstraintOptions& o, std::vector<Held>& scratch,
                std::vector<IkConstraint>& out) {
  int added = 0;
  if (t.kind == ProximityTerm::Kind::Floor || !(t.distance < o.activation)) return 0;
  // Unit direction in which the body point must move to get (further) out: away from the other
  // witness when apart, towards it (the way out the measure found) when penetrating.
  Eigen::Vector3d n = t.point - t.other_point;
  const double len = n.norm();
  if (len < 1e-9) return 0;
  n /= len;
  if (t.distance < 0) n = -n;
  if (t.kind == ProximityTerm::Kind::Obstacle) {
    hold_part(t.part, t.point, t.other_point + o.margin * n, n, o, "clearance", scratch, out, added);
  } else {
    const Eigen::Vector3d mid = 0.5 * (t.point + t.other_point);
    hold_part(t.part, t.point, mid + 0.5 * o.margin * n, n, o, "clearance (self)", scratch, out, added);
    hold_part(t.other, t.other_point, mid - 0.5 * o.margin * n, -n, o, "clearance (self)", scratch, out, added);
  }
  return added;
}

}  // namespace

int append_clearance_constraints(const BodyEvaluation& evaluation, const ClearanceConstraintOptions& o,
                                 std::vector<IkConstraint>& out) {
  int added = 0;
  std::vector<Held> scratch;
  for (const NearPair& t : evaluation.near) added += pair_planes(t, o, scratch, out);
  return added;
}

int ClearancePlanes::update(const BodyEvaluation& evaluation) {
  // The pairs of this evaluation, grouped by key: a key measured here replaces what it held.
  std::map<Key, std::vector<IkConstraint>> fresh;
  std::vector<Held> scratch;
  std::vector<IkConstraint> rows;  // one pair's planes (reused)
  int added = 0;
  for (const NearPair& t : evaluation.near) {
    rows.clear();
    if (pair_planes(t, options_, scratch, rows) == 0) continue;
    const Key k{int(t.kind), t.part.segment, t.kind == ProximityTerm::Kind::Obstacle ? t.obstacle : t.other.segment};
    std::vector<IkConstraint>& f = fresh[k];
    added += int(rows.size());
    f.insert(f.end(), std::make_move_iterator(rows.begin()), std::make_move_iterator(rows.end()));
  }
  for (auto& [k, rows] : fresh) planes_[k] = std::move(rows);
  return added;
}

void ClearancePlanes::append_to(std::vector<IkConstraint>& out) const {
  for (const auto& [k, rows] : planes_) out.insert(out.end(), rows.begin(), rows.end());
}

}  // namespace posture
