#include "posture/motion_library.hpp"

#include <cmath>
#include <filesystem>

#include "posture/kinematics.hpp"
#include "posture/reference_cache.hpp"

#include "posture/error.hpp"

namespace posture {

namespace {
std::string resolve(const std::string& data_dir, const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::path(path).is_absolute() || data_dir.empty()) return path;
  return (fs::path(data_dir) / path).string();
}
}  // namespace

MotionLibrary::MotionLibrary(const Figure& figure, BodyMap body, const PostureGraph& graph, Seat seat,
                             const std::string& data_dir)
    : figure_(&figure), body_(std::move(body)), graph_(&graph), seat_(std::move(seat)) {
  for (const PostureInfo& p : graph.postures()) {
    std::string file = p.goal.empty() ? "postures/" + snake_posture_name(p.name) + ".json" : p.goal;
    goals_.push_back(load_posture_goal(figure, body_, resolve(data_dir, file)));
  }
  for (std::size_t a = 0; a < graph.arcs().size(); ++a) {
    const ArcInfo& arc = graph.arcs()[a];
    const std::string& from = graph.postures()[arc.from].name;
    const std::string& to = graph.postures()[arc.to].name;
    std::string file = arc.motion.empty()
                           ? "motions/" + arc.letter + "_" + snake_posture_name(from) + "_to_" + snake_posture_name(to) + ".json"
                           : arc.motion;
    MotionSequence s = load_motion_sequence(figure, body_, resolve(data_dir, file));
    if (s.arc != arc.letter)
      throw InputError(s.file, "arc", "is \"" + s.arc + "\" but the graph uses this file for arc \"" + arc.letter + "\"");
    if (graph.find(s.from) != arc.from)
      throw InputError(s.file, "from", "is \"" + s.from + "\" but arc " + arc.letter + " starts at \"" + from + "\"");
    if (graph.find(s.to) != arc.to)
      throw InputError(s.file, "to", "is \"" + s.to + "\" but arc " + arc.letter + " ends at \"" + to + "\"");
    sequences_.push_back(std::move(s));
  }
}

bool MotionLibrary::on_seat(std::size_t posture) const {
  const PostureGoal& g = goals_.at(posture);
  bool seat = g.pelvis_on_seat;
  for (const auto& c : g.contacts) seat = seat || c.surface == "seat";
  return seat;
}

Eigen::VectorXd MotionLibrary::start_pose(std::size_t posture, const std::optional<Pose>& root) const {
  const Eigen::VectorXd& ref = reference_pose(posture);
  if (!root || on_seat(posture)) return ref;
  // The floor is the same everywhere: turning the whole figure about the vertical through its
  // pelvis and sliding it keeps every contact on the floor. The root's yaw is its outermost
  // rotation (it turns the body about the pelvis origin); its translation DOFs move the pelvis.
  const Eigen::Matrix3d R = root->linear();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  KinematicsData data(*figure_);
  forward_kinematics(*figure_, data, ref);
  const Eigen::Vector2d shift = root->translation().head<2>() - data.world[0].translation().head<2>();
  Eigen::VectorXd q = ref;
  q[0] += shift.x();
  q[1] += shift.y();
  q[3] = std::remainder(ref[3] + yaw, 2.0 * M_PI);
  return figure_->clamp(q);
}

const Eigen::VectorXd& MotionLibrary::reference_pose(std::size_t posture) const {
  auto it = reference_.find(posture);
  if (it != reference_.end()) return it->second;
  const PostureGoal& g = goals_[posture];
  // A seated posture is solved in front of its seat; all others over the origin.
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  if (on_seat(posture)) {
    xy = seat_.top.head<2>() + Eigen::Rotation2Dd(seat_.yaw) * Eigen::Vector2d(0.05, 0.0);
    yaw = seat_.yaw;
  }
  if (cache_dir_.empty())
    return reference_.emplace(posture, solve_reference_pose(*figure_, body_, g, seat_, xy, yaw)).first->second;
  const std::string path = reference_cache_path(cache_dir_, *figure_, g, seat_, on_seat(posture));
  if (auto cached = load_cached_reference(path, *figure_, body_, g, seat_, yaw))
    return reference_.emplace(posture, *cached).first->second;
  Eigen::VectorXd q = solve_reference_pose(*figure_, body_, g, seat_, xy, yaw);
  store_cached_reference(path, *figure_, g, q);
  return reference_.emplace(posture, std::move(q)).first->second;
}

}  // namespace posture
