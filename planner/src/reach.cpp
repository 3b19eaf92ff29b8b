#include "posture/reach.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "posture/error.hpp"
#include "posture/goal_escape.hpp"
#include "posture/ik.hpp"
#include "posture/json_input.hpp"
#include "posture/kinematics.hpp"

namespace posture {

namespace {

double parse_number(const std::string& s, const std::string& what) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size() || !std::isfinite(x))
    throw InputError("", "--dofs", "'" + s + "' is not a number (" + what + "); use name[:min:max[:preference]]");
  return x;
}

}  // namespace

std::vector<ReachDof> parse_reach_dofs(const std::string& list) {
  std::vector<ReachDof> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::vector<std::string> parts;
    std::stringstream is(item);
    std::string p;
    while (std::getline(is, p, ':')) parts.push_back(p);
    if (parts.empty() || parts[0].empty() || (parts.size() != 1 && parts.size() != 3 && parts.size() != 4))
      throw InputError("", "--dofs", "entry '" + item + "' must be name, name:min:max or name:min:max:preference");
    ReachDof d;
    d.name = parts[0];
    if (parts.size() >= 3) {
      d.min = parse_number(parts[1], "min");
      d.max = parse_number(parts[2], "max");
    }
    if (parts.size() == 4) d.preference = parse_number(parts[3], "preference");
    if (d.preference < 0) throw InputError("", "--dofs", "preference of " + d.name + " must be >= 0");
    out.push_back(d);
  }
  if (out.empty()) throw InputError("", "--dofs", "give at least one DOF name");
  return out;
}

ReachTask load_reach_task(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  const JsonField j(doc, path);
  ReachTask t;
  t.source = path;
  if (j.string_or("format", "") != "posture-reach-task")
    j.fail("not a reach task; set \"format\": \"posture-reach-task\"");
  if (j.has("version") && j["version"].integer() != 1) j["version"].fail("unsupported version; use 1");
  t.figure = j.string_or("figure", t.figure);
  t.scene = j["scene"].string();
  if (j.has("start")) {
    if (j["start"].is_string()) t.start_file = j["start"].string();
    else if (j["start"].is_object()) t.start = j["start"].value();
    else j["start"].fail("must be a pose object or a pose file name");
  }
  t.site = j["site"].string();
  t.goal = j["goal"].vec3();
  if (j.has("goal_tolerance")) t.goal_tolerance = j["goal_tolerance"].positive();
  const JsonField dofs = j["dofs"];
  if (!dofs.is_array() || dofs.size() == 0) dofs.fail("must be a non-empty array of {\"name\": ...}");
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    const JsonField e = dofs[i];
    ReachDof d;
    d.name = e["name"].string();
    if (e.has("min")) d.min = e["min"].number();
    if (e.has("max")) d.max = e["max"].number();
    if (d.min && d.max && !(*d.max > *d.min)) e["max"].fail("must be greater than min");
    if (e.has("preference")) d.preference = e["preference"].non_negative();
    t.dofs.push_back(d);
  }
  if (t.dofs.size() > 16) dofs.fail("at most 16 DOFs can be searched (the paper uses up to 5; the grid is sparse, so more are feasible while the search stays lazy)");
  if (j.has("grid")) {
    t.grid = j["grid"].integer();
    if (t.grid < 2 || t.grid > 1000) j["grid"].fail("must be between 2 and 1000 cells per DOF");
  }
  if (j.has("order")) {
    try {
      t.order = parse_search_order(j["order"].string());
    } catch (const std::invalid_argument&) {
      j["order"].fail("must be \"greedy\", \"best-first\" or \"astar\"");
    }
  }
  if (j.has("lazy")) t.lazy = j["lazy"].boolean();
  if (j.has("weights")) {
    const Eigen::VectorXd w = j["weights"].vector();
    if (w.size() != 3) j["weights"].fail("must be three numbers [f1, f2, f3] summing to 1");
    t.weights = {w[0], w[1], w[2]};
    try {
      t.weights.validate();
    } catch (const std::invalid_argument& e) {
      j["weights"].fail(e.what());
    }
  }
  if (j.has("comfort")) {
    const JsonField c = j["comfort"];
    t.comfort.balance = c.has("balance") ? c["balance"].non_negative() : 0.0;
    t.comfort.stress = c.has("stress") ? c["stress"].non_negative() : 0.0;
    t.comfort.step_torque = c.has("step_torque") ? c["step_torque"].non_negative() : 0.0;
    t.comfort.preference = c.has("preference") ? c["preference"].non_negative() : 1.0;
  }
  if (j.has("distance")) {
    t.distance = j["distance"].string();
    if (t.distance != "analytic" && t.distance != "sensor") j["distance"].fail("must be \"analytic\" or \"sensor\"");
  }
  if (j.has("budget")) {
    const JsonField b = j["budget"];
    if (b.has("max_checks")) t.budget.max_checks = b["max_checks"].integer();
    if (b.has("max_expansions")) t.budget.max_expansions = b["max_expansions"].integer();
    if (b.has("max_seconds")) t.budget.max_seconds = b["max_seconds"].positive();
  }
  return t;
}

Eigen::VectorXd reach_start_pose(const Figure& figure, const Scene* scene, const Eigen::VectorXd& pose) {
  Eigen::VectorXd q = pose;
  if (scene && scene->figure_root && figure.dof_count() >= 6) {
    const Pose& p = *scene->figure_root;
    q[0] += p.translation().x();
    q[1] += p.translation().y();
    q[2] += p.translation().z();
    q[3] += std::atan2(p.linear()(1, 0), p.linear()(0, 0));
  }
  return q;
}

Eigen::VectorXd ReachProblem::to_full(const Eigen::VectorXd& x) const {
  Eigen::VectorXd q = q_base;
  for (std::size_t i = 0; i < dofs.size(); ++i) q[dofs[i]] = x[Eigen::Index(i)];
  return q;
}

ReachProblem make_reach_problem(const Figure& figure, BodyProximity& body, int site, const Eigen::Vector3d& goal,
                                double goal_tolerance, const std::vector<int>& dofs, const Eigen::VectorXd& lower,
                                const Eigen::VectorXd& upper, const Eigen::VectorXd& q_start) {
  ReachProblem rp;
  rp.dofs = dofs;
  rp.q_base = q_start;
  const int d = static_cast<int>(dofs.size());
  rp.problem.lower = lower;
  rp.problem.upper = upper;
  rp.problem.start.resize(d);
  for (int i = 0; i < d; ++i) rp.problem.start[i] = q_start[dofs[std::size_t(i)]];
  auto data = std::make_shared<KinematicsData>(figure);
  const Figure* fig = &figure;
  BodyProximity* b = &body;
  const ReachProblem* self = nullptr;
  (void)self;
  const std::vector<int> dof_copy = dofs;
  const Eigen::VectorXd base = q_start;
  auto full = [dof_copy, base](const Eigen::VectorXd& x) {
    Eigen::VectorXd q = base;
    for (std::size_t i = 0; i < dof_copy.size(); ++i) q[dof_copy[i]] = x[Eigen::Index(i)];
    return q;
  };
  // Validity is cached per state: a step's samples are shared by the steps a -> c and c -> a,
  // and a cell centre may be checked as a cell and as the goal connection's start.
  auto cache = std::make_shared<std::unordered_map<std::string, bool>>();
  auto valid = [b, full, cache](const Eigen::VectorXd& x) {
    std::string key(reinterpret_cast<const char*>(x.data()), std::size_t(x.size()) * sizeof(double));
    const auto it = cache->find(key);
    if (it != cache->end()) return it->second;
    const bool free = b->evaluate(full(x)).free;
    cache->emplace(std::move(key), free);
    return free;
  };
  rp.problem.valid = valid;
  rp.problem.motion_valid = [valid](const Eigen::VectorXd& a, const Eigen::VectorXd& c) {
    const double resolution = 0.03;  // rad: largest joint step between checked states
    const int steps = motion_steps(a, c, resolution);
    // Bisection order (the middle first, then the quarters, ...): a colliding step is found after
    // fewer checks than walking it from one end. The samples are the same points either way.
    // The samples run from the lower-ordered end so that a -> c and c -> a share them.
    const bool flip = std::lexicographical_compare(c.data(), c.data() + c.size(), a.data(), a.data() + a.size());
    const Eigen::VectorXd& from = flip ? c : a;
    const Eigen::VectorXd& to = flip ? a : c;
    std::vector<std::pair<int, int>> spans{{0, steps}};
    for (std::size_t k = 0; k < spans.size(); ++k) {
      const auto [lo, hi] = spans[k];
      if (hi - lo < 2) continue;
      const int mid = (lo + hi) / 2;
      if (!valid(from + (to - from) * (double(mid) / steps))) return false;
      spans.push_back({lo, mid});
      spans.push_back({mid, hi});
    }
    return true;
  };
  rp.problem.clearance = [b, full](const Eigen::VectorXd& x) { return b->evaluate(full(x)).clearance; };
  rp.problem.goal_distance = [fig, data, full, site, goal](const Eigen::VectorXd& x) {
    forward_kinematics(*fig, *data, full(x));
    return (site_position(*fig, *data, site) - goal).norm();
  };
  rp.problem.goal_tolerance = goal_tolerance;

  // A goal state by inverse kinematics over the search DOFs (collisions ignored); kept if it
  // reaches the goal within the tolerance and lies inside the search box.
  std::vector<std::string> names;
  for (int i : dofs) names.push_back(figure.dof_names()[std::size_t(i)]);
  IkConstraint c = IkConstraint::point_to_point(figure, figure.sites[std::size_t(site)].name, goal, JointSet::list(names));
  IkOptions io;
  io.max_iterations = 200;
  KinematicsData kd(figure);
  const IkResult ik = solve_ik(figure, kd, q_start, {c}, io);
  if (!ik.residual.empty() && ik.residual[0] <= goal_tolerance) {
    Eigen::VectorXd g(d);
    bool inside = true;
    for (int i = 0; i < d; ++i) {
      g[i] = ik.q[dofs[std::size_t(i)]];
      inside = inside && g[i] >= lower[i] && g[i] <= upper[i];
    }
    if (inside) rp.problem.goal_state = g;
  }
  return rp;
}

ReachResult plan_reach(const Figure& figure, const Scene& scene, const ReachTask& task, const Eigen::VectorXd& q_start,
                       BodyProximityOptions proximity) {
  const std::string file = task.source;
  const int site = figure.site_index(task.site);
  if (site < 0) throw InputError(file, task.source.empty() ? "--site" : "site", "unknown site '" + task.site + "'");
  if (task.dofs.empty() || task.dofs.size() > 16)
    throw InputError(file, task.source.empty() ? "--dofs" : "dofs", "give 1 to 16 DOFs to search");
  ReachResult out;
  const int d = static_cast<int>(task.dofs.size());
  Eigen::VectorXd lower(d), upper(d);
  std::vector<double> pref;
  for (int i = 0; i < d; ++i) {
    const ReachDof& rd = task.dofs[std::size_t(i)];
    const std::string field = task.source.empty() ? "--dofs" : "dofs[" + std::to_string(i) + "]";
    const int k = figure.dof_index(rd.name);
    if (k < 0) throw InputError(file, field, "unknown DOF '" + rd.name + "'; see `posture figure` for the names");
    if (k < 6) throw InputError(file, field, "the root's DOFs cannot be searched; name joint DOFs");
    if (std::find(out.dofs.begin(), out.dofs.end(), k) != out.dofs.end())
      throw InputError(file, field, "DOF '" + rd.name + "' is listed twice");
    out.dofs.push_back(k);
    lower[i] = std::max(rd.min.value_or(figure.q_min()[k]), figure.q_min()[k]);
    upper[i] = std::min(rd.max.value_or(figure.q_max()[k]), figure.q_max()[k]);
    if (!(upper[i] > lower[i])) throw InputError(file, field, "empty range inside the joint limits");
    if (q_start[k] < lower[i] || q_start[k] > upper[i])
      throw InputError(file, field, "the start pose's value lies outside the searched range; widen min/max");
    pref.push_back(rd.preference);
  }
  const std::vector<bool> moving = moving_segments(figure, out.dofs);

  proximity.distance = task.distance;
  proximity.moving_dofs = out.dofs;
  BodyProximity body(figure, &scene, proximity, &moving, &q_start);
  ReachProblem rp = make_reach_problem(figure, body, site, task.goal, task.goal_tolerance, out.dofs, lower, upper, q_start);
  ComfortModel comfort(figure, out.dofs, pref, q_start, task.comfort);
  rp.problem.comfort = [&comfort](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return comfort(a, b); };

  GridSearchOptions go;
  go.cells = task.grid;
  go.order = task.order;
  go.weights = task.weights;
  go.termination = task.budget;
  go.lazy = task.lazy;
  out.search = grid_search(rp.problem, go);
  out.final_distance = out.search.best_goal_distance;
  out.goal_reached = out.search.status == GridSearchResult::Status::Solved && out.final_distance <= task.goal_tolerance;

  Trajectory& tr = out.trajectory;
  tr.figure = figure.source;
  tr.scene = scene.source;
  tr.dof_names = figure.dof_names();
  tr.fps = 10.0;
  KinematicsData kd(figure);
  for (std::size_t i = 0; i < out.search.path.size(); ++i) {
    TrajectoryFrame f;
    f.t = double(i) / tr.fps;
    f.q = rp.to_full(out.search.path[i]);
    f.clearance = out.search.path_clearance[i];
    forward_kinematics(figure, kd, f.q);
    f.com = kd.com;
    f.motions = {"reach"};
    f.escape = "search";
    tr.frames.push_back(f);
  }
  tr.goal_reached = out.goal_reached;
  tr.note = out.search.message;
  nlohmann::json cells = nlohmann::json::array();
  for (const SearchedCell& c : out.search.cells)
    cells.push_back({{"q", std::vector<double>(c.q.data(), c.q.data() + c.q.size())},
                     {"promise", c.promise},
                     {"free", c.free},
                     {"expanded", c.expanded}});
  std::vector<std::string> names;
  for (int k : out.dofs) names.push_back(figure.dof_names()[std::size_t(k)]);
  tr.extra = {{"kind", "reach"},
              {"site", task.site},
              {"goal", {task.goal.x(), task.goal.y(), task.goal.z()}},
              {"dofs", names},
              {"grid", task.grid},
              {"order", to_string(task.order)},
              {"weights", {task.weights.comfort, task.weights.closeness, task.weights.free_space}},
              {"status", to_string(out.search.status)},
              {"cells_visited", out.search.cells_visited},
              {"cells_checked", out.search.cells_checked},
              {"grid_cells", out.search.grid_cells},
              {"edge_checks", out.search.edge_checks},
              {"collision_checks", body.evaluations()},
              {"final_distance", out.final_distance},
              {"seconds", out.search.seconds},
              {"distance", body.method()},
              {"cells", cells}};
  return out;
}

}  // namespace posture
