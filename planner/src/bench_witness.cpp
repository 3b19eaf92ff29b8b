// The planner-neutral witness: a bidirectional breadth-first flood fill over a fine joint lattice.
#include "posture/bench_witness.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <unordered_map>

namespace posture::bench {
namespace {

struct Point {
  std::vector<int> k;  // lattice indices: start + k·step
  int parent = -1;     // -1: a fill's root, -2: colliding (never entered), -3: free, not reached yet
  int fill = 0;        // 0: from the start, 1: from the goal
};

struct IndexHash {
  std::size_t operator()(const std::vector<int>& v) const {
    std::size_t h = 0x9e3779b97f4a7c15ULL;
    for (int x : v) h = (h ^ std::size_t(std::uint32_t(x))) * 0x100000001b3ULL;
    return h;
  }
};

}  // namespace

LatticeWitness lattice_witness(const std::function<bool(const Eigen::VectorXd&)>& valid,
                               const std::function<bool(const Eigen::VectorXd&, const Eigen::VectorXd&)>& motion_free,
                               const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, const Eigen::VectorXd& start,
                               const Eigen::VectorXd& goal, double step, long max_checks, int edge_samples) {
  LatticeWitness out;
  const Eigen::Index d = start.size();
  auto state = [&](const std::vector<int>& k) {
    Eigen::VectorXd x = start;
    for (Eigen::Index i = 0; i < d; ++i) x[i] += step * k[std::size_t(i)];
    return x;
  };
  auto inside = [&](const Eigen::VectorXd& x) {
    return (x.array() >= lower.array()).all() && (x.array() <= upper.array()).all();
  };
  auto check = [&](const Eigen::VectorXd& x) {
    ++out.checks;
    return valid(x);
  };
  // The points between a lattice step's ends (none at the motion resolution itself).
  auto edge_free = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    for (int s = 1; s < edge_samples; ++s)
      if (!check(a + (b - a) * (double(s) / edge_samples))) return false;
    return true;
  };
  // The goal's nearest lattice point inside the bounds, and the goal's link to it.
  std::vector<int> kg(static_cast<std::size_t>(d));
  for (Eigen::Index i = 0; i < d; ++i) {
    int k = int(std::lround((goal[i] - start[i]) / step));
    while (start[i] + step * k > upper[i]) --k;
    while (start[i] + step * k < lower[i]) ++k;
    kg[std::size_t(i)] = k;
  }
  const Eigen::VectorXd g_lattice = state(kg);
  if (!check(g_lattice) || !motion_free(g_lattice, goal)) return out;

  std::vector<Point> points;
  std::unordered_map<std::vector<int>, int, IndexHash> index;
  std::deque<int> frontier[2];
  auto add = [&](std::vector<int> k, int parent, int fill) {
    points.push_back({k, parent, fill});
    const int id = int(points.size()) - 1;
    index.emplace(std::move(k), id);
    frontier[fill].push_back(id);
    return id;
  };
  add(std::vector<int>(std::size_t(d), 0), -1, 0);
  if (kg != points[0].k) add(kg, -1, 1);
  int meet_from = -1, meet_to = -1;
  if (points.size() == 1) meet_from = meet_to = 0;
  while (meet_from < 0) {
    if (frontier[0].empty() || frontier[1].empty()) {
      out.exhausted = true;
      break;
    }
    if (out.checks >= max_checks) break;
    const int f = frontier[1].size() < frontier[0].size() ? 1 : 0;
    const int cur = frontier[f].front();
    frontier[f].pop_front();
    for (Eigen::Index i = 0; i < d && meet_from < 0; ++i)
      for (int s : {-1, 1}) {
        std::vector<int> k = points[std::size_t(cur)].k;
        k[std::size_t(i)] += s;
        const Eigen::VectorXd from = state(points[std::size_t(cur)].k);
        auto it = index.find(k);
        if (it != index.end()) {
          const int other = it->second;
          const Point& o = points[std::size_t(other)];
          if (o.parent == -3) {  // free, but its step from another point collided: try this one
            if (!edge_free(from, state(k))) continue;
            points[std::size_t(other)].parent = cur;
            points[std::size_t(other)].fill = f;
            frontier[f].push_back(other);
            continue;
          }
          if (o.parent != -2 && o.fill != f && edge_free(from, state(k))) {  // the other fill's: met
            meet_from = f == 0 ? cur : other;
            meet_to = f == 0 ? other : cur;
            break;
          }
          continue;
        }
        const Eigen::VectorXd x = state(k);
        if (!inside(x)) continue;
        if (!check(x)) {
          points.push_back({k, -2, f});  // colliding: recorded, never entered
          index.emplace(std::move(k), int(points.size()) - 1);
          continue;
        }
        if (!edge_free(from, x)) {
          points.push_back({k, -3, f});  // free, not reached (the step collides)
          index.emplace(std::move(k), int(points.size()) - 1);
          continue;
        }
        add(std::move(k), cur, f);
      }
  }
  out.points = long(points.size());
  if (meet_from < 0) return out;
  std::vector<Eigen::VectorXd> head;
  for (int n = meet_from; n >= 0; n = points[std::size_t(n)].parent) head.push_back(state(points[std::size_t(n)].k));
  std::reverse(head.begin(), head.end());
  head.front() = start;  // exactly the start (start + 0·step is start)
  if (meet_to != meet_from)
    for (int n = meet_to; n >= 0; n = points[std::size_t(n)].parent) head.push_back(state(points[std::size_t(n)].k));
  if ((head.back() - goal).lpNorm<Eigen::Infinity>() > 0) head.push_back(goal);
  // Straight runs along one DOF are one segment each (the same poses, fewer corners).
  std::vector<Eigen::VectorXd> path{head.front()};
  for (std::size_t i = 1; i < head.size(); ++i) {
    if (path.size() >= 2 && i + 1 < head.size()) {
      const Eigen::VectorXd a = head[i] - path.back(), b = path.back() - path[path.size() - 2];
      if ((a.cwiseAbs().array() > 0).count() == 1 && (b.cwiseAbs().array() > 0).count() == 1 &&
          ((a.array() != 0) == (b.array() != 0)).all() && a.dot(b) > 0) {
        path.back() = head[i];
        continue;
      }
    }
    path.push_back(head[i]);
  }
  out.path = std::move(path);
  return out;
}

}  // namespace posture::bench
