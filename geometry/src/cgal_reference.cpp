// CGAL reference distances (see cgal_reference.hpp): the only CGAL translation unit besides the
// convex hull, so that the rest of the code never pays CGAL's compile time.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Gmpzf.h>
#include <CGAL/Homogeneous.h>
#include <CGAL/Polytope_distance_d.h>
#include <CGAL/Polytope_distance_d_traits_3.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include "posture/cgal_reference.hpp"

#include <limits>
#include <stdexcept>

namespace posture::cgal {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;
using Tri = K::Triangle_3;
using TriIt = std::vector<Tri>::const_iterator;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, TriIt>>>;
using SM = CGAL::Surface_mesh<P3>;

P3 pt(const Eigen::Vector3d& v) { return P3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ev(const P3& p) { return Eigen::Vector3d(p.x(), p.y(), p.z()); }

}  // namespace

ReferenceResult polytope_distance(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  using ET = CGAL::Gmpzf;
  using HK = CGAL::Homogeneous<ET>;
  using Traits = CGAL::Polytope_distance_d_traits_3<HK>;
  using PD = CGAL::Polytope_distance_d<Traits>;
  if (a.empty() || b.empty()) throw std::invalid_argument("polytope_distance: empty point set");
  std::vector<HK::Point_3> pa, pb;
  for (const auto& v : a) pa.emplace_back(ET(v.x()), ET(v.y()), ET(v.z()), ET(1));
  for (const auto& v : b) pb.emplace_back(ET(v.x()), ET(v.y()), ET(v.z()), ET(1));
  PD pd(pa.begin(), pa.end(), pb.begin(), pb.end());
  ReferenceResult r;
  r.distance = std::sqrt(std::max(0.0, CGAL::to_double(pd.squared_distance_numerator()) /
                                           CGAL::to_double(pd.squared_distance_denominator())));
  auto realizing = [](auto it) {
    double c[4];
    for (int k = 0; k < 4; ++k, ++it) c[k] = CGAL::to_double(*it);
    return Eigen::Vector3d(c[0] / c[3], c[1] / c[3], c[2] / c[3]);
  };
  r.point_a = realizing(pd.realizing_point_p_coordinates_begin());
  r.point_b = realizing(pd.realizing_point_q_coordinates_begin());
  return r;
}

double polytope_penetration_depth(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                                  Eigen::Vector3d* normal) {
  std::vector<P3> w;
  w.reserve(a.size() * b.size());
  for (const auto& x : a)
    for (const auto& y : b) w.push_back(pt(x - y));
  SM hull;
  CGAL::convex_hull_3(w.begin(), w.end(), hull);
  const P3 origin(0, 0, 0);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitX();
  for (auto f : hull.faces()) {
    std::vector<P3> v;
    for (auto u : CGAL::vertices_around_face(hull.halfedge(f), hull)) v.push_back(hull.point(u));
    // Hull facets are oriented outwards; the origin is inside iff it is on the negative side of all.
    if (K::Plane_3(v[0], v[1], v[2]).oriented_side(origin) == CGAL::ON_POSITIVE_SIDE) return 0.0;
    const Eigen::Vector3d p0 = ev(v[0]);
    Eigen::Vector3d n = (ev(v[1]) - p0).cross(ev(v[2]) - p0);
    if (n.norm() == 0) continue;
    n.normalize();
    const double d = n.dot(p0);
    if (d < best) {
      best = d;
      best_n = n;
    }
  }
  if (normal) *normal = best_n;
  return std::max(0.0, best);
}

std::vector<Eigen::Vector3d> polytope_vertices(const Shape& s) {
  std::vector<Eigen::Vector3d> out;
  if (const auto* b = std::get_if<Box>(&s.geometry)) {
    for (int c = 0; c < 8; ++c)
      out.push_back(s.pose * Eigen::Vector3d((c & 1 ? 0.5 : -0.5) * b->size.x(), (c & 2 ? 0.5 : -0.5) * b->size.y(),
                                             (c & 4 ? 0.5 : -0.5) * b->size.z()));
  } else if (const auto* c = std::get_if<ConvexPolyhedron>(&s.geometry)) {
    for (const auto& v : c->hull->vertices) out.push_back(s.pose * v);
  } else {
    throw std::invalid_argument("polytope_vertices: only boxes and convex polyhedra are polytopes");
  }
  return out;
}

struct MeshReference::Impl {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> faces;
  std::vector<Tri> triangles;
  Tree tree;
  SM sm;
  bool closed = false;
  std::unique_ptr<CGAL::Side_of_triangle_mesh<SM, K>> side;
};

MeshReference::MeshReference(const TriangleMesh& mesh, const Pose& pose) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  for (const auto& v : mesh.vertices) m.vertices.push_back(pose * v);
  m.faces = mesh.triangles;
  for (const auto& t : m.faces) m.triangles.emplace_back(pt(m.vertices[std::size_t(t[0])]), pt(m.vertices[std::size_t(t[1])]),
                                                         pt(m.vertices[std::size_t(t[2])]));
  m.tree.insert(m.triangles.begin(), m.triangles.end());
  m.tree.accelerate_distance_queries();
  std::vector<SM::Vertex_index> vi;
  for (const auto& v : m.vertices) vi.push_back(m.sm.add_vertex(pt(v)));
  bool ok = true;
  for (const auto& t : m.faces)
    ok = ok && m.sm.add_face(vi[std::size_t(t[0])], vi[std::size_t(t[1])], vi[std::size_t(t[2])]) != SM::null_face();
  m.closed = ok && CGAL::is_closed(m.sm);
  if (m.closed) m.side = std::make_unique<CGAL::Side_of_triangle_mesh<SM, K>>(m.sm);
}

MeshReference::~MeshReference() = default;

double MeshReference::point_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest) const {
  const P3 c = impl_->tree.closest_point(pt(p));
  if (closest) *closest = ev(c);
  return std::sqrt(CGAL::to_double(CGAL::squared_distance(pt(p), c)));
}

double MeshReference::segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) const {
  const K::Segment_3 s(pt(p0), pt(p1));
  if (impl_->tree.do_intersect(s)) return 0.0;
  // Every triangle closer than the nearer endpoint meets the segment's box grown by that distance.
  const double ub = std::min(point_distance(p0), point_distance(p1));
  const Eigen::Vector3d lo = p0.cwiseMin(p1).array() - ub, hi = p0.cwiseMax(p1).array() + ub;
  double best2 = ub * ub;
  // A segment and a triangle that do not meet are closest at an endpoint of the segment or on an
  // edge of the triangle.
  for (int t : triangles_in_box(lo, hi)) {
    const Tri& T = impl_->triangles[std::size_t(t)];
    for (int k = 0; k < 3; ++k)
      best2 = std::min(best2, CGAL::to_double(CGAL::squared_distance(s, K::Segment_3(T.vertex(k), T.vertex(k + 1)))));
    best2 = std::min({best2, CGAL::to_double(CGAL::squared_distance(s.source(), T)),
                      CGAL::to_double(CGAL::squared_distance(s.target(), T))});
  }
  return std::sqrt(best2);
}

double MeshReference::triangle_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) const {
  const Tri q(pt(a), pt(b), pt(c));
  if (impl_->tree.do_intersect(q)) return 0.0;
  const double ub = std::min({point_distance(a), point_distance(b), point_distance(c)});
  const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c).array() - ub, hi = a.cwiseMax(b).cwiseMax(c).array() + ub;
  double best2 = ub * ub;
  for (int t : triangles_in_box(lo, hi))
    best2 = std::min(best2, CGAL::to_double(CGAL::squared_distance(q, impl_->triangles[std::size_t(t)])));
  return std::sqrt(best2);
}

std::vector<int> MeshReference::triangles_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
  std::vector<Tree::Primitive_id> ids;
  impl_->tree.all_intersected_primitives(CGAL::Bbox_3(lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()),
                                         std::back_inserter(ids));
  std::vector<int> out;
  for (const auto& id : ids) out.push_back(int(id - impl_->triangles.begin()));
  return out;
}

std::array<Eigen::Vector3d, 3> MeshReference::triangle(int t) const {
  const auto& f = impl_->faces[std::size_t(t)];
  return {impl_->vertices[std::size_t(f[0])], impl_->vertices[std::size_t(f[1])], impl_->vertices[std::size_t(f[2])]};
}

bool MeshReference::inside(const Eigen::Vector3d& p) const {
  return impl_->side && (*impl_->side)(pt(p)) == CGAL::ON_BOUNDED_SIDE;
}

bool MeshReference::closed() const { return impl_->closed; }

}  // namespace posture::cgal
