// ProposedFrame::final_constraints (pose_filter.hpp): the filter sees each motion goal where its
// motion ends, not only this frame's interpolated target (Motion::end_goals), so collision
// avoidance's goal escape can aim past a target still moving through an obstacle.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "motion_fixture.hpp"
#include "posture/timeline.hpp"

using namespace posture;

namespace {

// Records, per frame (round 0), the targets of every point goal in both lists and checks that the
// two lists correspond (same size, same constraints in the same order).
class RecordingFilter final : public PoseFilter {
 public:
  struct Seen {
    Eigen::Vector3d now, end;
  };
  std::map<std::string, std::vector<Seen>> goals;  // by constraint name, one per frame it is active
  int calls = 0, without_final = 0, mismatched = 0, other_changed = 0;
  FrameVerdict accept(const ProposedFrame& f) override {
    ++calls;
    FrameVerdict v;
    v.q = *f.proposed;
    if (!f.final_constraints) {
      ++without_final;
      return v;
    }
    const auto& now = *f.constraints;
    const auto& end = *f.final_constraints;
    if (now.size() != end.size()) {
      ++mismatched;
      return v;
    }
    for (std::size_t i = 0; i < now.size(); ++i) {
      if (now[i].name != end[i].name || now[i].type != end[i].type || now[i].point.segment != end[i].point.segment ||
          now[i].weight != end[i].weight || now[i].priority != end[i].priority) {
        ++mismatched;
        continue;
      }
      const bool reach_goal = now[i].name.rfind("right hand", 0) == 0;  // arc u's three reaches
      if (!reach_goal && now[i].target != end[i].target) ++other_changed;
      if (f.round == 0 && now[i].type == IkConstraint::Type::PointToPoint && !now[i].is_support)
        goals[now[i].name].push_back({now[i].target, end[i].target});
    }
    return v;
  }
};

}  // namespace

// Arc u (Stand -> Hand over Box, data/motions/u_stand_to_hand_over_box.json): three reaches of the
// right hand, each held globally afterwards. While a reach runs, the filter sees its target move
// and its final target stay where the reach ends; everything else is the frame's own constraint.
TEST(FinalGoals, FilterSeesWhereEachReachEnds) {
  testing_motion::Shipped s("graphs/hand_in_box.json");
  const std::size_t u = *s.graph.arc_by_letter("u");
  RecordingFilter filter;
  const Trajectory t = run_arcs(*s.library, {u}, s.library->reference_pose(0), {}, &filter);
  ASSERT_GT(filter.calls, 0);
  EXPECT_EQ(filter.without_final, 0);
  EXPECT_EQ(filter.mismatched, 0);
  EXPECT_EQ(filter.other_changed, 0) << "only the motions' goals have an end of their own";
  for (const char* name : {"right hand to the box's open side", "right hand into the box", "right hand above the lid"}) {
    SCOPED_TRACE(name);
    const auto it = filter.goals.find(name);
    ASSERT_NE(it, filter.goals.end());
    const std::vector<RecordingFilter::Seen>& seen = it->second;
    ASSERT_GT(seen.size(), 10u);
    // The end is one point for the whole motion, and the target arrives there on the last frame.
    for (const RecordingFilter::Seen& x : seen) EXPECT_LT((x.end - seen.front().end).norm(), 1e-12);
    EXPECT_LT((seen.back().now - seen.back().end).norm(), 1e-9);
    // Early in the motion the target is far from its end (each reach travels 25-40 cm).
    EXPECT_GT((seen.front().now - seen.front().end).norm(), 0.2);
  }
  // After the last reach the arm's "hold global location" behaviour holds the last reach's end.
  const auto hold = filter.goals.find("right arm reach");
  ASSERT_NE(hold, filter.goals.end());
  const Eigen::Vector3d last_end = filter.goals.at("right hand above the lid").back().end;
  EXPECT_LT((hold->second.back().now - last_end).norm(), 1e-12);
  EXPECT_LT((hold->second.back().end - last_end).norm(), 1e-12);
  EXPECT_EQ(filter.calls, int(t.frames.size()) - 1) << "one call a frame (the filter never changes a pose)";
}
