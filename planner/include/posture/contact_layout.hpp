#pragma once
// Where an arc's landing contacts go (issue 4, chained paths): the target posture's reference pose
// gives every one of its floor contacts a place relative to the others. When a contact motion
// starts, the contacts that stay planted from then on (the anchors: planted now, contacts of the
// target posture, moved by no motion of the arc that is not over by then; a contact that landed
// earlier in the arc counts) are matched to their places in that reference layout by a rigid
// motion of the floor (a turn about Z and a shift, least squares); every other floor contact of the
// target posture lands where that motion maps its reference place. So an arc ends with its contacts
// laid out as in its posture's reference pose, which is what the next arc's data was written for,
// wherever the previous arc started.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "posture/behaviour_state.hpp"
#include "posture/body_map.hpp"
#include "posture/figure.hpp"
#include "posture/motion_sequence.hpp"
#include "posture/posture_goal.hpp"

namespace posture {

/// Per contact group of `body`: the world points where a landing contact of `to` is placed (empty:
/// not placed: not a floor contact of `to`, an anchor, or there is no anchor yet). `state` holds
/// the contacts planted at time `now` of the arc (s); `to_reference` is `to`'s reference pose.
/// The turn is fitted when the anchors come from two or more contact groups; with one group (a
/// single foot, whose own yaw says little about the body's) it is `start_turn` (layout_turn at the
/// arc's start), or without one the change of heading since the reference pose.
std::vector<std::vector<Eigen::Vector3d>> landing_layout(const Figure& figure, const BodyMap& body,
                                                         const PostureGoal& to, const Eigen::VectorXd& to_reference,
                                                         const MotionSequence& arc, const BehaviourState& state,
                                                         double now, std::optional<double> start_turn = std::nullopt);

/// The turn about Z (rad) of the floor contacts of `posture` planted in `state` relative to where
/// `posture`'s reference pose (`reference`) has them, least squares over their points; nullopt
/// when fewer than two of its contact groups are planted on the floor.
std::optional<double> layout_turn(const Figure& figure, const BodyMap& body, const PostureGoal& posture,
                                  const Eigen::VectorXd& reference, const BehaviourState& state);

}  // namespace posture
