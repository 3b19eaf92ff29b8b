#pragma once
// An independent re-check of a transit with a reach (not the filter's own record): every frame
// against the scene and the body itself with a fresh analytic BodyProximity, the straight motion
// between consecutive frames sampled every 0.01 rad (the floor aside, which a motion between two
// poses above it cannot pass through), and the right palm against the reach's goal: the pelvis of
// the frame before the reach starts plus `offset` (as the reach motion reads it).
#include <algorithm>
#include <cmath>
#include <string>

#include "posture/avoidance_model.hpp"
#include "posture/kinematics.hpp"
#include "posture/motion_check.hpp"
#include "posture/trajectory_io.hpp"

namespace posture::test {

struct ReachRecheck {
  int penetrating = 0;     // frames with a pair deeper than 1 mm
  int blocked_moves = 0;   // frame-to-frame motions passing through something deeper than 1 mm
  int escape_frames = 0;   // frames recording an escape
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // the reach's goal, m
  Eigen::Vector3d final_palm = Eigen::Vector3d::Zero();
  double final_error = 1e9;  // palm to target at the last frame, m
};

// Whether the straight joint motion from a to b, sampled every 0.01 rad, passes through something
// deeper than body's penetration_tolerance (the floor aside when body's options leave it out).
// (posture's one motion check, motion_check.hpp).
inline bool motion_blocked(BodyProximity& body, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return !check_motion(body, a, b, 0.01).free;
}

inline ReachRecheck recheck_reach(const Trajectory& t, const std::string& scene_file, double reach_start,
                                  const Eigen::Vector3d& offset) {
  ReachRecheck r;
  const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const Scene s = load_scene(scene_file);
  BodyProximity body(f, &s);
  KinematicsData d(f);
  const std::size_t before = std::size_t(std::lround(reach_start * t.fps)) - 1;
  if (t.frames.size() <= before) return r;
  forward_kinematics(f, d, t.frames[before].q);
  r.target = d.world[0].translation() + offset;
  for (std::size_t i = 0; i < t.frames.size(); ++i) {
    const TrajectoryFrame& fr = t.frames[i];
    if (!body.evaluate(fr.q).free) ++r.penetrating;
    if (!fr.escape.empty()) ++r.escape_frames;
    if (i > 0 && motion_blocked(body, t.frames[i - 1].q, fr.q)) ++r.blocked_moves;
  }
  forward_kinematics(f, d, t.frames.back().q);
  r.final_palm = site_position(f, d, f.site_index("right_palm"));
  r.final_error = (r.final_palm - r.target).norm();
  return r;
}

}  // namespace posture::test
