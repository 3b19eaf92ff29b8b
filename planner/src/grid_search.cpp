#include "posture/grid_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <unordered_map>

namespace posture {

SearchOrder parse_search_order(const std::string& s) {
  if (s == "best-first") return SearchOrder::BestFirst;
  if (s == "astar") return SearchOrder::AStar;
  if (s == "greedy") return SearchOrder::Greedy;
  throw std::invalid_argument("order must be greedy, best-first or astar, got '" + s + "'");
}
std::string to_string(SearchOrder o) {
  switch (o) {
    case SearchOrder::AStar: return "astar";
    case SearchOrder::Greedy: return "greedy";
    case SearchOrder::BestFirst: break;
  }
  return "best-first";
}
std::string to_string(GridSearchResult::Status s) {
  switch (s) {
    case GridSearchResult::Status::Solved: return "solved";
    case GridSearchResult::Status::NoPath: return "no_path";
    case GridSearchResult::Status::Budget: return "budget";
  }
  return "?";
}

namespace {

struct Node {
  std::vector<int> idx;
  Eigen::VectorXd q;  // its state: the cell centre, or where an extra step direction reached
  int parent = -1;
  bool free = false;
  bool checked = true;  // lazy mode: false until the cell is taken from the open list
  bool closed = false;
  double promise = 0.0;
  double g = 0.0;
  double goal_distance = 0.0;
  int record = -1;  // index into result.cells
  int tree = 0;     // 0: grown from the start; 1: from the goal state (bidirectional)
  bool step_ok = false;  // lazy: the step from the parent is already checked free
};

struct OpenEntry {
  double key;   // larger first
  long order;   // FIFO among equal keys
  int node;
  bool operator<(const OpenEntry& o) const {
    if (key != o.key) return key < o.key;
    return order > o.order;
  }
};

}  // namespace

GridSearchResult grid_search(const CSpaceProblem& p, GridSearchOptions opt) {
  const int d = p.dimension();
  if (d < 1 || d > 16) throw std::invalid_argument("grid search needs 1..16 DOFs");
  if (p.upper.size() != d || p.start.size() != d) throw std::invalid_argument("grid search: bounds/start sizes differ");
  if (!p.valid || !p.goal_distance) throw std::invalid_argument("grid search: validity checker and goal needed");
  if (opt.cells < 2) throw std::invalid_argument("grid search: --grid must be at least 2 cells per DOF");
  if (!(opt.astar_weight >= 1.0)) throw std::invalid_argument("grid search: the A* weight must be >= 1");
  for (int i = 0; i < d; ++i)
    if (!(p.upper[i] > p.lower[i])) throw std::invalid_argument("grid search: empty range for DOF " + std::to_string(i));
  opt.weights.validate();

  GridSearchResult r;
  r.grid_cells = 1;
  for (int i = 0; i < d; ++i)
    r.grid_cells = r.grid_cells > std::numeric_limits<long>::max() / opt.cells ? std::numeric_limits<long>::max()
                                                                                : r.grid_cells * opt.cells;
  Termination term = opt.termination;
  term.start();

  const Eigen::VectorXd width = (p.upper - p.lower) / opt.cells;
  // Cell i spans [origin + i·width, origin + (i+1)·width); indices 0 .. last. Anchored at the
  // start, the grid is shifted so the start is a centre, and one more cell fits at the top end
  // (cells whose centre leaves the bounds are not used).
  Eigen::VectorXd origin = p.lower;
  std::vector<int> last(std::size_t(d), opt.cells - 1);
  if (opt.anchor_at_start)
    for (int i = 0; i < d; ++i) {
      const double k = std::floor((p.start[i] - p.lower[i]) / width[i]);
      origin[i] = p.start[i] - (k + 0.5) * width[i];
      last[std::size_t(i)] = int(std::floor((p.upper[i] - origin[i]) / width[i] - 0.5));
    }
  auto cell_of = [&](const Eigen::VectorXd& q) {
    std::vector<int> idx(static_cast<std::size_t>(d));
    for (int i = 0; i < d; ++i)
      idx[std::size_t(i)] = std::clamp(int(std::floor((q[i] - origin[i]) / width[i])), 0, last[std::size_t(i)]);
    return idx;
  };
  auto centre = [&](const std::vector<int>& idx) {
    Eigen::VectorXd q(d);
    for (int i = 0; i < d; ++i) q[i] = origin[i] + (idx[std::size_t(i)] + 0.5) * width[i];
    return q;
  };
  auto in_grid = [&](const std::vector<int>& idx) {
    for (int i = 0; i < d; ++i) {
      if (idx[std::size_t(i)] < 0 || idx[std::size_t(i)] > last[std::size_t(i)]) return false;
      const double c = origin[i] + (idx[std::size_t(i)] + 0.5) * width[i];
      if (c < p.lower[i] - 1e-12 || c > p.upper[i] + 1e-12) return false;
    }
    return true;
  };
  struct KeyHash {
    std::size_t operator()(const std::vector<int>& v) const {
      std::size_t h = 0x9e3779b97f4a7c15ULL;
      for (int x : v) h = (h ^ std::size_t(std::uint32_t(x))) * 0x100000001b3ULL;
      return h;
    }
  };

  const double start_goal = p.goal_distance(p.start);
  std::optional<std::vector<int>> goal_cell;
  if (p.goal_state) goal_cell = cell_of(*p.goal_state);
  auto comfort = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return p.comfort ? p.comfort(a, b) : 1.0; };
  const std::vector<int> start_cell = cell_of(p.start);
  auto heuristic = [&](const Node& n) {
    if (goal_cell) {
      const std::vector<int>& target = n.tree == 0 ? *goal_cell : start_cell;
      double s = 0;
      for (int i = 0; i < d; ++i) {
        const double diff = n.idx[std::size_t(i)] - target[std::size_t(i)];
        s += diff * diff;
      }
      return std::sqrt(s);
    }
    return opt.cells * (1.0 - closeness(n.goal_distance, start_goal));
  };
  auto is_goal = [&](const Node& n) {
    return n.goal_distance <= p.goal_tolerance || (goal_cell && n.idx == *goal_cell);
  };

  std::vector<Node> nodes;
  std::unordered_map<std::vector<int>, int, KeyHash> index;  // sparse: only the cells reached
  std::priority_queue<OpenEntry> open;
  long order = 0;
  bool budget_hit = false;

  auto check = [&](const Eigen::VectorXd& q) {
    ++r.cells_checked;
    return p.valid(q);
  };
  auto budget_left = [&]() {
    if (term.max_checks > 0 && r.cells_checked >= term.max_checks) return false;
    if (term.max_expansions > 0 && r.cells_visited >= term.max_expansions) return false;
    if (term.time_out()) return false;
    return !term.outside_budget_spent();
  };
  // Free-space factor: share of free neighbours (each unseen neighbour is checked and recorded).
  std::function<int(const std::vector<int>&)> lookup_or_check;
  auto neighbours = [&](const std::vector<int>& idx) {
    std::vector<std::vector<int>> out;
    for (int i = 0; i < d; ++i)
      for (int s : {-1, 1}) {
        std::vector<int> n = idx;
        n[std::size_t(i)] += s;
        if (!in_grid(n)) continue;
        out.push_back(std::move(n));
      }
    return out;
  };
  auto add_node = [&](const std::vector<int>& idx, bool free, const Eigen::VectorXd* q = nullptr) {
    Node n;
    n.idx = idx;
    n.q = q ? *q : centre(idx);
    n.free = free;
    nodes.push_back(n);
    const int id = int(nodes.size()) - 1;
    index.emplace(idx, id);
    SearchedCell c;
    c.q = nodes.back().q;
    c.free = free;
    r.cells.push_back(c);
    nodes.back().record = int(r.cells.size()) - 1;
    return id;
  };
  auto free_space = [&](const std::vector<int>& idx) {
    const auto nb = neighbours(idx);
    if (nb.empty()) return 0.0;
    int free = 0;
    for (const auto& n : nb) {
      auto it = index.find(n);
      if (it != index.end()) {
        free += nodes[std::size_t(it->second)].free;
      } else if (opt.lazy) {
        ++free;  // not known to collide
      } else {
        const bool f = check(centre(n));
        add_node(n, f);
        free += f;
      }
    }
    return double(free) / double(nb.size());
  };

  // The moves out of an expanded node: one cell along each DOF (to the neighbouring centres),
  // then one cell along each of the problem's extra step directions (off-centre states, filed
  // under the cell they fall in; a step that stays in its cell or leaves the bounds is dropped).
  auto steps_from = [&](int id) {
    std::vector<std::pair<std::vector<int>, Eigen::VectorXd>> out;
    for (auto& nidx : neighbours(nodes[std::size_t(id)].idx)) {
      Eigen::VectorXd q = centre(nidx);
      out.emplace_back(std::move(nidx), std::move(q));
    }
    if (!p.step_directions) return out;
    const Eigen::VectorXd from = nodes[std::size_t(id)].q;
    for (const Eigen::VectorXd& dir : p.step_directions(from)) {
      if (dir.size() != d) throw std::invalid_argument("grid search: a step direction has the wrong size");
      const double cells_along = dir.cwiseQuotient(width).lpNorm<Eigen::Infinity>();
      if (!(cells_along > 1e-12) || !std::isfinite(cells_along)) continue;
      const Eigen::VectorXd q = from + dir / cells_along;
      if ((q.array() < p.lower.array() - 1e-12).any() || (q.array() > p.upper.array() + 1e-12).any()) continue;
      std::vector<int> nidx = cell_of(q);
      if (nidx == nodes[std::size_t(id)].idx || !in_grid(nidx)) continue;
      out.emplace_back(std::move(nidx), q);
    }
    return out;
  };

  const double w_h = opt.astar_weight;
  const bool greedy = opt.order == SearchOrder::Greedy;
  std::priority_queue<OpenEntry> open_goal;  // the goal tree's (bidirectional)
  // A tree's root: its state as it is (not the cell centre), fully promising, opened first.
  auto add_root = [&](int tree, const Eigen::VectorXd& q, double distance) {
    const int id = add_node(cell_of(q), true, &q);
    Node& n = nodes[std::size_t(id)];
    n.tree = tree;
    n.goal_distance = distance;
    n.promise = 1.0;
    r.cells[std::size_t(n.record)].promise = promising_index(opt.weights, true, 1.0, 0.0, 0.0);
    (tree == 0 ? open : open_goal).push({opt.order == SearchOrder::AStar ? -w_h * heuristic(n) : 1.0, order++, id});
    return id;
  };
  // Start node: the start state itself (it may be colliding: the search leaves it).
  const int start_id = add_root(0, p.start, start_goal);
  nodes[std::size_t(start_id)].free = r.cells[0].free = check(p.start);

  int found = -1;
  bool connected = false;  // found is linked to goal_state by a checked straight motion
  int goal_free = -1;      // goal_state checked: -1 not yet, 0 colliding, 1 free
  auto goal_state_free = [&]() {  // checked once, when first needed
    if (goal_free < 0) {
      ++r.cells_checked;
      goal_free = p.valid(*p.goal_state) ? 1 : 0;
    }
    return goal_free == 1;
  };
  auto reaches_goal_state = [&](const Eigen::VectorXd& from) {  // free, and a checked straight motion
    if (!goal_state_free()) return false;
    if (!p.motion_valid) return true;
    ++r.edge_checks;
    return p.motion_valid(from, *p.goal_state);
  };
  int best = start_id;  // closest to the goal among expanded
  double best_connect = std::numeric_limits<double>::infinity();

  // Bidirectional: a second tree grows from the goal state towards the start, with the same
  // ordering (its closeness measured to the start state). Each tree's cells are its own; a step
  // of one tree into a cell the other has expanded joins them (the step checked), and every
  // expanded cell that comes closer to the other tree's nearest expanded cell than any of its own
  // tree before (within connect_radius) tries the straight motion to it.
  const bool bidir = opt.bidirectional && goal_cell && !greedy && *goal_cell != start_cell &&
                     goal_state_free();
  const double goal_start = p.goal_state ? (*p.goal_state - p.start).norm() : 0.0;
  auto target_distance = [&](int tree, const Eigen::VectorXd& q) {
    return tree == 0 ? p.goal_distance(q) : (q - p.start).norm();
  };
  const int goal_root = bidir ? add_root(1, *p.goal_state, goal_start) : -1;
  std::priority_queue<OpenEntry>* const opens[2] = {&open, &open_goal};
  const int roots[2] = {start_id, goal_root};
  const double root_distance[2] = {start_goal, goal_start};
  std::vector<int> expanded_of[2];  // connection targets: each tree's expanded cells and root
  if (nodes[0].free) expanded_of[0].push_back(start_id);
  if (bidir) expanded_of[1].push_back(goal_root);
  double tree_connect[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  int meet[2] = {-1, -1};  // the joined nodes of tree 0 and tree 1
  // The goal tree starts once the start tree has gone bidirectional_after expansions without
  // coming closer to the goal (it is in a local minimum); before, it only holds the goal state.
  bool goal_tree_on = opt.bidirectional_after <= 0;
  long since_closer = 0;
  // Joins tree t's node `cur` to the other tree's node `other` when the straight motion between
  // them is free (checked, with a motion validator).
  auto join = [&](int t, int cur, int other) {
    if (p.motion_valid) {
      ++r.edge_checks;
      if (!p.motion_valid(nodes[std::size_t(cur)].q, nodes[std::size_t(other)].q)) return false;
    }
    meet[t] = cur;
    meet[1 - t] = other;
    return true;
  };
  // Lazy: checks a cell's own state the first time it is needed; a colliding cell is closed.
  auto cell_free = [&](Node& n) {
    if (!n.checked) {
      n.checked = true;
      n.free = check(n.q);
      r.cells[std::size_t(n.record)].free = n.free;
      if (!n.free) {
        r.cells[std::size_t(n.record)].promise = 0.0;
        n.closed = true;
      }
    }
    return n.free;
  };
  // Lazy: checks the step into n from its parent (with a motion validator); when it collides, n
  // is unreached again (another expanded neighbour may still reach it).
  auto step_free = [&](Node& n) {
    if (!p.motion_valid) return true;
    ++r.edge_checks;
    n.step_ok = p.motion_valid(nodes[std::size_t(n.parent)].q, n.q);
    if (!n.step_ok) n.parent = -1;
    return n.step_ok;
  };
  while (!open.empty() || !open_goal.empty()) {
    if (!budget_left()) {
      budget_hit = true;
      break;
    }
    int t = 0;  // the tree that expands now: the one whose best open cell has the higher key
    if (bidir && goal_tree_on) {
      // A tree that drained has searched its whole component: no path at this resolution.
      if (opens[0]->empty() || opens[1]->empty()) break;
      t = opens[1]->top().key > opens[0]->top().key ? 1 : 0;
      // Neither starves: a tree with under a third of the other's expansions goes next.
      if (expanded_of[t].size() > 8 + 3 * expanded_of[1 - t].size()) t = 1 - t;
    } else if (open.empty()) {
      break;
    }
    std::priority_queue<OpenEntry>& op = *opens[t];
    const int root = roots[t];
    const int cur = op.top().node;
    op.pop();
    if (nodes[std::size_t(cur)].closed) continue;
    if (cur != root && nodes[std::size_t(cur)].parent < 0) continue;  // lazy: a stale entry
    if (nodes[std::size_t(cur)].tree != t) continue;                   // taken over by the other tree
    if (opt.lazy && cur != root) {
      Node& n = nodes[std::size_t(cur)];
      if (!cell_free(n)) continue;                // the cell itself, first
      if (!n.step_ok && !step_free(n)) continue;  // then the step into it from its parent
    }
    nodes[std::size_t(cur)].closed = true;
    r.cells[std::size_t(nodes[std::size_t(cur)].record)].expanded = true;
    ++r.cells_visited;
    if (t == 1) ++r.goal_tree_cells;
    if (t == 0) {
      if (nodes[std::size_t(cur)].goal_distance < nodes[std::size_t(best)].goal_distance) {
        best = cur;
        since_closer = 0;
      } else if (++since_closer >= opt.bidirectional_after) {
        goal_tree_on = true;
      }
    }
    const Eigen::VectorXd qc = nodes[std::size_t(cur)].q;
    if (bidir && p.motion_valid && opt.connect_radius > 0) {  // towards the other tree's nearest cell
      int nearest = -1;
      double nd = std::numeric_limits<double>::infinity();
      for (int m : expanded_of[1 - t]) {
        const double dist = (nodes[std::size_t(m)].q - qc).lpNorm<Eigen::Infinity>();
        if (dist < nd) nd = dist, nearest = m;
      }
      if (nearest >= 0 && nd < tree_connect[t] && nd <= opt.connect_radius) {
        tree_connect[t] = nd;
        ++r.goal_connections;
        if (join(t, cur, nearest)) break;
      }
    }
    if (cur != roots[t]) expanded_of[t].push_back(cur);
    if (t == 0 && cur != start_id && is_goal(nodes[std::size_t(cur)])) {
      if (nodes[std::size_t(cur)].goal_distance <= p.goal_tolerance || !p.goal_state ||
          (*p.goal_state - qc).norm() == 0) {
        found = cur;
        // Within the tolerance: the goal state is appended too when it is free and reachable.
        if (p.goal_state && (*p.goal_state - qc).norm() > 0) {
          connected = reaches_goal_state(qc);
        }
        break;
      }
      // The goal cell: done if the goal state is free and reachable from its centre; else the
      // search goes on (another way into the goal may be free).
      if (reaches_goal_state(qc)) {
        found = cur;
        connected = true;
        break;
      }
    }
    if (!bidir && opt.connect_radius > 0 && p.goal_state && p.motion_valid && nodes[std::size_t(cur)].free) {
      const double gd = (*p.goal_state - qc).lpNorm<Eigen::Infinity>();
      if (gd < best_connect && gd <= opt.connect_radius) {
        best_connect = gd;
        const bool goal_free_now = goal_state_free();
        ++r.goal_connections;
        ++r.edge_checks;
        if (goal_free_now && p.motion_valid(qc, *p.goal_state)) {
          found = cur;
          connected = true;
          break;
        }
      }
    }
    // Greedy (the paper's "from the current pose ... the neighbour with the highest value is
    // chosen"): the newest expansion's neighbours come before all older ones.
    const double stamp = greedy ? 2.0 * double(r.cells_visited) : 0.0;
    const double from_root = root_distance[t];
    for (const auto& [nidx, q_step] : steps_from(cur)) {
      if (!budget_left()) {
        budget_hit = true;
        break;
      }
      int id;
      auto it = index.find(nidx);
      if (it == index.end()) {
        if (opt.lazy) {
          id = add_node(nidx, true, &q_step);
          nodes[std::size_t(id)].checked = false;
        } else {
          id = add_node(nidx, check(q_step), &q_step);
        }
      } else {
        id = it->second;
      }
      const Eigen::VectorXd qn = nodes[std::size_t(id)].q;  // a cell keeps the state it was first reached at
      if (bidir && nodes[std::size_t(id)].tree != t) {
        const Node& o = nodes[std::size_t(id)];
        if ((o.closed && o.free) || id == roots[1 - t]) {  // expanded by the other tree (or its root): join
          if (join(t, cur, id)) break;
          continue;
        }
        if (o.closed) continue;
        if (o.parent >= 0) {  // the other tree's, not yet expanded: check it and its step now
          Node& m = nodes[std::size_t(id)];
          if (!cell_free(m)) continue;
          if (step_free(m)) {
            if (join(t, cur, id)) break;
            continue;
          }  // unreached again: this tree may take it below
        }
        nodes[std::size_t(id)].tree = t;  // unreached again (its step collided): this tree takes it
        r.cells[std::size_t(o.record)].promise = 0.0;  // scored again, for this tree
      }
      if (nodes[std::size_t(id)].closed || !nodes[std::size_t(id)].free) continue;
      if (opt.order == SearchOrder::BestFirst && nodes[std::size_t(id)].parent >= 0) continue;
      if (greedy && nodes[std::size_t(id)].parent == cur) continue;
      if (p.motion_valid && !opt.lazy) {
        ++r.edge_checks;
        if (!p.motion_valid(qc, qn)) continue;
      }
      Node& n = nodes[std::size_t(id)];
      const double cmf = comfort(qc, qn);
      const double step_cost = 1.0 + (1.0 - cmf);
      const bool first_time = n.parent < 0 && id != start_id;
      const bool scored = n.record >= 0 && r.cells[std::size_t(n.record)].promise > 0;  // lazy re-entry
      if (first_time && !scored) n.goal_distance = target_distance(t, qn);
      n.tree = t;
      if (opt.order != SearchOrder::AStar) {
        if (greedy && !first_time) {  // greedy: the newest expansion takes it over (and its turn)
          n.parent = cur;
          n.step_ok = false;
          op.push({stamp + n.promise, order++, id});
          continue;
        }
        if (!first_time) continue;  // scored once, by its first parent
        const double fs = opt.weights.free_space > 0 && !scored ? free_space(nidx) : 0.0;
        Node& nn = nodes[std::size_t(id)];  // free_space may grow the vector
        nn.parent = cur;
        nn.step_ok = false;
        if (scored) {  // lazy: re-entered after its first parent's step collided
          op.push({stamp + nn.promise, order++, id});
          continue;
        }
        nn.promise = promising_index(opt.weights, true, cmf, closeness(nn.goal_distance, from_root), fs);
        r.cells[std::size_t(nn.record)].promise = nn.promise;
        op.push({stamp + nn.promise, order++, id});
      } else {
        const double g = nodes[std::size_t(cur)].g + step_cost;
        if (first_time || g < n.g) {
          n.g = g;
          n.parent = cur;
          n.step_ok = false;
          const double fs = opt.weights.free_space > 0 && first_time && !scored ? free_space(nidx) : 0.0;
          Node& nn = nodes[std::size_t(id)];
          if (first_time && !scored) {
            nn.promise = promising_index(opt.weights, true, cmf, closeness(nn.goal_distance, from_root), fs);
            r.cells[std::size_t(nn.record)].promise = nn.promise;
          }
          op.push({-(nn.g + w_h * heuristic(nn)), order++, id});
        }
      }
    }
    if (meet[0] >= 0) break;
  }

  if (meet[0] >= 0) found = meet[0];
  const int end = found >= 0 ? found : best;
  std::vector<int> chain;
  for (int n = end; n >= 0; n = nodes[std::size_t(n)].parent) {
    chain.push_back(n);
    if (n == start_id) break;
  }
  std::reverse(chain.begin(), chain.end());
  for (int n : chain) r.path.push_back(nodes[std::size_t(n)].q);
  if (meet[1] >= 0)  // the goal tree's part: from where they joined back to the goal state
    for (int n = meet[1]; n >= 0; n = nodes[std::size_t(n)].parent) r.path.push_back(nodes[std::size_t(n)].q);
  if (found >= 0) {
    r.status = GridSearchResult::Status::Solved;
    r.message = "reached the goal cell";
    if (connected) r.path.push_back(*p.goal_state);
  } else if (budget_hit || term.outside_budget_spent()) {
    r.status = GridSearchResult::Status::Budget;
    r.message = std::string(term.outside_budget_spent() ? "the caller's budget ran out" : "search budget exhausted") +
                " (checks " + std::to_string(r.cells_checked) + ", expansions " + std::to_string(r.cells_visited) +
                ", " + std::to_string(term.elapsed()) + " s); returning the path to the cell closest to the goal";
  } else {
    r.status = GridSearchResult::Status::NoPath;
    r.message = "every reachable free cell searched without reaching the goal; returning the closest";
  }
  r.best_goal_distance = p.goal_distance(r.path.back());
  for (const auto& q : r.path)
    r.path_clearance.push_back(p.clearance ? p.clearance(q) : std::numeric_limits<double>::quiet_NaN());
  r.seconds = term.elapsed();
  return r;
}

}  // namespace posture
