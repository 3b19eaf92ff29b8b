#pragma once
// Offline planning of one hard reach (paper Fig. 8): move a site (e.g. the right palm) to a
// goal point with only a few DOFs (e.g. two shoulder DOFs and the elbow), collision-free, by the
// lazy grid search of grid_search.hpp. The rest of the body is frozen at the start pose.
//
// Task file (JSON, "posture-reach-task" version 1; paths relative to the data directory):
//   {"format": "posture-reach-task", "version": 1,
//    "figure": "figures/human.json", "scene": "scenes/table_reach.json",
//    "start": {"right_shoulder_flex": 1.2, ...},   // pose object as in a pose file (optional)
//    "site": "right_palm", "goal": [0.45, -0.2, 0.55], "goal_tolerance": 0.05,
//    "dofs": [{"name": "right_shoulder_flex", "min": -0.5, "max": 2.0, "preference": 1.0}, ...],
//    "grid": 10, "order": "best-first", "weights": [0.5, 0.5, 0.0],
//    "comfort": {"balance": 0, "stress": 0, "step_torque": 0, "preference": 1},
//    "distance": "analytic",
//    "budget": {"max_checks": 100000, "max_expansions": 100000, "max_seconds": 10}}
// "min"/"max" default to the joint limits, "preference" to 1.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "posture/avoidance_model.hpp"
#include "posture/comfort.hpp"
#include "posture/figure.hpp"
#include "posture/grid_search.hpp"
#include "posture/scene.hpp"
#include "posture/trajectory.hpp"

namespace posture {

struct ReachDof {
  std::string name;
  std::optional<double> min, max;  // rad; default: the joint limits
  double preference = 1.0;
};

struct ReachTask {
  std::string source;              // task file ("" when built from the command line)
  std::string figure = "figures/human.json";
  std::string scene;
  nlohmann::json start = nlohmann::json::object();  // pose object (pose_from_json); {} = neutral
  std::string start_file;          // or a pose file (resolved by the caller)
  std::string site;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  double goal_tolerance = 0.05;    // m
  std::vector<ReachDof> dofs;
  int grid = 10;
  SearchOrder order = SearchOrder::BestFirst;
  bool lazy = true;                // check a cell and the step into it when expanded (GridSearchOptions::lazy)
  PromiseWeights weights;
  ComfortWeights comfort;
  std::string distance = "analytic";
  Termination budget;
};

/// Reads and validates a task file (InputError naming the file and field on bad input).
ReachTask load_reach_task(const std::string& path);
/// Parses "name[:min:max[:preference]]" entries (radians) separated by commas.
std::vector<ReachDof> parse_reach_dofs(const std::string& list);

/// Full start pose: the task's start pose placed where the scene puts the figure.
Eigen::VectorXd reach_start_pose(const Figure& figure, const Scene* scene, const Eigen::VectorXd& pose);

struct ReachResult {
  GridSearchResult search;
  Trajectory trajectory;           // one frame per path pose; extra: cells and counts
  bool goal_reached = false;
  double final_distance = 0.0;     // site to goal at the last path pose, m
  std::vector<int> dofs;           // figure DOF indices searched
};

/// Plans the reach from q_start (full pose). Throws InputError(task.source, field, ...) for
/// unknown DOF or site names, more than 16 DOFs, empty ranges.
ReachResult plan_reach(const Figure& figure, const Scene& scene, const ReachTask& task, const Eigen::VectorXd& q_start,
                       BodyProximityOptions proximity = {});

/// The C-space problem of a reach (exposed so other planners, e.g. OMPL's, can run on it with
/// the same checker). The returned problem keeps references to `body` and `figure`.
struct ReachProblem {
  CSpaceProblem problem;
  std::vector<int> dofs;
  Eigen::VectorXd q_base;
  Eigen::VectorXd to_full(const Eigen::VectorXd& x) const;
};
ReachProblem make_reach_problem(const Figure& figure, BodyProximity& body, int site, const Eigen::Vector3d& goal,
                                double goal_tolerance, const std::vector<int>& dofs, const Eigen::VectorXd& lower,
                                const Eigen::VectorXd& upper, const Eigen::VectorXd& q_start);

}  // namespace posture
