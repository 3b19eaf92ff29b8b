#pragma once
// Everything the timeline needs for one figure and one posture graph: the posture goals of the
// graph's postures, the motion sequences of its arcs, the seat, and the solved reference pose of
// each posture (cached: solved once, on first use).
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "posture/body_map.hpp"
#include "posture/figure.hpp"
#include "posture/motion_sequence.hpp"
#include "posture/posture_goal.hpp"
#include "posture/posture_graph.hpp"
#include "posture/seat.hpp"

namespace posture {

class MotionLibrary {
 public:
  /// Loads the goal of every posture ("goal" of the graph entry, else postures/<snake_name>.json)
  /// and the sequence of every arc ("motion" of the arc, else motions/<letter>_<from>_to_<to>.json),
  /// paths relative to data_dir unless absolute. Checks that each sequence's "arc", "from" and
  /// "to" match the graph. Throws InputError naming the file and field.
  MotionLibrary(const Figure& figure, BodyMap body, const PostureGraph& graph, Seat seat, const std::string& data_dir);

  const Figure& figure() const { return *figure_; }
  const BodyMap& body() const { return body_; }
  const PostureGraph& graph() const { return *graph_; }
  const Seat& seat() const { return seat_; }
  const PostureGoal& goal(std::size_t posture) const { return goals_[posture]; }
  const MotionSequence& sequence(std::size_t arc) const { return sequences_[arc]; }
  /// The posture's solved pose (pelvis over the origin, heading +X; Sit on Chair over the seat).
  const Eigen::VectorXd& reference_pose(std::size_t posture) const;
  /// Where a run starting in `posture` begins when a scene places the figure (scene "figure":
  /// the root's floor position x, y and heading yaw; its height, roll and pitch are the
  /// posture's): the reference pose moved over `root` and turned to its heading. A posture on the
  /// seat stays on the seat (the seat places it). Without a root: reference_pose(posture).
  Eigen::VectorXd start_pose(std::size_t posture, const std::optional<Pose>& root) const;
  /// True if the posture rests on the seat (a seat contact or the pelvis height above the seat).
  bool on_seat(std::size_t posture) const;
  /// Keep solved reference poses in `dir` (reference_cache.hpp): reference_pose() loads a cached
  /// pose that still meets its posture, else solves and writes it. "" (default): memory only.
  void set_reference_cache(std::string dir) { cache_dir_ = std::move(dir); }

 private:
  const Figure* figure_;
  BodyMap body_;
  const PostureGraph* graph_;
  Seat seat_;
  std::vector<PostureGoal> goals_;
  std::vector<MotionSequence> sequences_;
  mutable std::map<std::size_t, Eigen::VectorXd> reference_;
  std::string cache_dir_;
};

}  // namespace posture
