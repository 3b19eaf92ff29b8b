// Inverse kinematics: reachable goals to 1e-4 m within limits, failure on unreachable goals,
// joint sets, orientation and plane constraints, and priorities (reach while feet hold and the
// COM stays over the feet).
#include <gtest/gtest.h>
#include <unistd.h>

#include <limits>
#include <utility>
#include <vector>

#include "kinematics_fixtures.hpp"
#include "posture/ik.hpp"
#include "posture/site_travel.hpp"
#include "posture/kinematics.hpp"

namespace posture {
namespace {

class IkTest : public ::testing::Test {
 protected:
  const Figure& f = test::human();
  KinematicsData d{f};

  bool within_limits(const Eigen::VectorXd& q) const {
    return ((q - f.q_min()).array() >= -1e-12).all() && ((f.q_max() - q).array() >= -1e-12).all();
  }
  std::vector<Eigen::Vector2d> feet_polygon(const Eigen::VectorXd& q) {
    forward_kinematics(f, d, q);
    std::vector<Eigen::Vector2d> pts;
    for (const char* side : {"left_", "right_"})
      for (const char* c : {"heel_medial", "heel_lateral", "ball_medial", "ball_lateral"})
        pts.push_back(site_position(f, d, f.site_index(std::string(side) + c)).head<2>());
    return convex_hull_2d(pts);
  }
};

TEST_F(IkTest, ReachesRandomReachableGoalsWithTheArmChain) {
  // Goals are where the right palm is in random arm poses: reachable by construction.
  std::mt19937 rng(42);
  const std::vector<bool> arm = JointSet::chain("right_clavicle").resolve(f, f.segment("right_hand"));
  int solved = 0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd q_goal = f.neutral();
    Eigen::VectorXd r = test::random_pose(f, rng);
    for (int i = 0; i < f.dof_count(); ++i)
      if (arm[i]) q_goal[i] = r[i];
    forward_kinematics(f, d, q_goal);
    const Eigen::Vector3d goal = site_position(f, d, f.site_index("right_palm"));
    IkConstraint c = IkConstraint::point_to_point(f, "right_palm", goal, JointSet::chain("right_clavicle"));
    IkOptions opt;
    opt.max_iterations = 200;
    IkResult res = solve_ik(f, d, f.neutral(), {c}, opt);
    EXPECT_TRUE(within_limits(res.q));
    // only the chain moved
    for (int i = 0; i < f.dof_count(); ++i)
      if (!arm[i]) {
        EXPECT_EQ(res.q[i], f.neutral()[i]);
      }
    forward_kinematics(f, d, res.q);
    const double err = (site_position(f, d, f.site_index("right_palm")) - goal).norm();
    EXPECT_NEAR(err, res.residual[0], 1e-12);
    if (res.converged) {
      EXPECT_LT(err, 1e-4);
      ++solved;
    }
  }
  // Local IK from the neutral pose can stall in a local minimum against a limit for a few goals.
  EXPECT_GE(solved, trials * 9 / 10);
}

TEST_F(IkTest, ReachGoalsInFrontOfTheBodyAllConverge) {
  const int palm = f.site_index("right_palm");
  forward_kinematics(f, d, f.neutral());
  const Eigen::Vector3d shoulder = site_position(f, d, f.site_index("right_shoulder"));
  for (double dx : {0.25, 0.4, 0.5})
    for (double dy : {-0.2, 0.0, 0.2})
      for (double dz : {-0.3, 0.0, 0.3}) {
        const Eigen::Vector3d goal = shoulder + Eigen::Vector3d(dx, dy, dz);
        IkResult res = solve_ik(f, d, f.neutral(),
                                {IkConstraint::point_to_point(f, "right_palm", goal, JointSet::chain("lumbar_lower"))});
        ASSERT_TRUE(res.converged) << goal.transpose() << " residual " << res.residual[0];
        EXPECT_LT(res.residual[0], 1e-4);
        EXPECT_LE(res.iterations, 100);
        forward_kinematics(f, d, res.q);
        EXPECT_LT((site_position(f, d, palm) - goal).norm(), 1e-4);
        EXPECT_TRUE(within_limits(res.q));
      }
}

TEST_F(IkTest, UnreachableGoalReportsFailureWithinTheBudget) {
  IkOptions opt;
  opt.max_iterations = 60;
  const Eigen::Vector3d far(3.0, -0.2, 1.4);  // 3 m in front: out of reach of the arm chain
  IkResult res = solve_ik(f, d, f.neutral(),
                          {IkConstraint::point_to_point(f, "right_palm", far, JointSet::chain("right_clavicle"))}, opt);
  EXPECT_FALSE(res.converged);
  EXPECT_LE(res.iterations, opt.max_iterations);
  EXPECT_GT(res.residual[0], 2.0);
  EXPECT_TRUE(within_limits(res.q));
  // It still gets as close as it can: the palm ends well forward of where it started.
  forward_kinematics(f, d, res.q);
  EXPECT_GT(site_position(f, d, f.site_index("right_palm")).x(), 0.5);
}

TEST_F(IkTest, GoalOutsideTheJointLimitsIsNotReached) {
  // Behind the back at hip height with the shoulder only: needs more extension than 60°.
  forward_kinematics(f, d, f.neutral());
  const Eigen::Vector3d goal = site_position(f, d, f.site_index("right_shoulder")) + Eigen::Vector3d(-0.55, 0, -0.1);
  IkResult res = solve_ik(f, d, f.neutral(),
                          {IkConstraint::point_to_point(f, "right_elbow", goal, JointSet::chain("right_upper_arm"))});
  EXPECT_FALSE(res.converged);
  EXPECT_TRUE(within_limits(res.q));
  const int ext = f.dof_index("right_shoulder_flex");
  EXPECT_NEAR(res.q[ext], f.q_min()[ext], 1e-9);  // pinned at its extension limit
}

TEST_F(IkTest, ExplicitDofListMovesOnlyThoseDofs) {
  forward_kinematics(f, d, f.neutral());
  const Eigen::Vector3d start = site_position(f, d, f.site_index("left_index_tip"));
  const Eigen::Vector3d goal = start + Eigen::Vector3d(0.05, 0, 0.03);
  JointSet js = JointSet::list({"left_elbow_flex", "left_shoulder_flex"});
  IkResult res = solve_ik(f, d, f.neutral(), {IkConstraint::point_to_point(f, "left_index_tip", goal, js)});
  for (int i = 0; i < f.dof_count(); ++i)
    if (f.dof_names()[i] != "left_elbow_flex" && f.dof_names()[i] != "left_shoulder_flex") {
      EXPECT_EQ(res.q[i], f.neutral()[i]) << f.dof_names()[i];
    }
  // 2 DOFs cannot reach an arbitrary 3-D goal exactly, but they move the tip toward it.
  EXPECT_LT(res.residual[0], (goal - start).norm());
}

TEST_F(IkTest, OrientationConstraintFull) {
  const Eigen::Matrix3d goal =
      (Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  IkResult res = solve_ik(f, d, f.neutral(), {IkConstraint::orientation(f, "head", goal, JointSet::chain("thorax_lower"))});
  ASSERT_TRUE(res.converged) << res.residual[0];
  forward_kinematics(f, d, res.q);
  EXPECT_LT(Eigen::AngleAxisd(goal * d.world[f.segment("head")].linear().transpose()).angle(), 1e-3);
}

TEST_F(IkTest, OrientationConstraintSingleAxis) {
  // Point the forearm (its local -Z) forward: constrain only the local Z axis.
  IkConstraint c = IkConstraint::orientation(f, "right_forearm",
                                             (Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY())).toRotationMatrix(),
                                             JointSet::chain("right_upper_arm"));
  c.axes = Eigen::Vector3i(0, 0, 1);
  IkResult res = solve_ik(f, d, f.neutral(), {c});
  ASSERT_TRUE(res.converged) << res.residual[0];
  forward_kinematics(f, d, res.q);
  const Eigen::Vector3d z = d.world[f.segment("right_forearm")].linear().col(2);
  EXPECT_NEAR(z.x(), -1.0, 1e-5);  // local +Z points backward, so the forearm (-Z) points forward
}

TEST_F(IkTest, KneeOntoTheFloorPlane) {
  // Kneel the left knee onto the floor while the right foot holds: point-to-plane on the root
  // chain (the whole body may move) with the right sole held.
  std::vector<IkConstraint> cs = {
      IkConstraint::hold(f, "right_sole", JointSet::chain("pelvis"), 0),
      IkConstraint::hold(f, "right_heel", JointSet::chain("pelvis"), 0),
      IkConstraint::point_to_plane(f, "left_knee_front", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(),
                                   JointSet::chain("pelvis"), 1),
  };
  IkOptions opt;
  opt.max_iterations = 200;
  IkResult res = solve_ik(f, d, f.neutral(), cs, opt);
  ASSERT_TRUE(res.converged) << res.residual[0] << " " << res.residual[1] << " " << res.residual[2];
  forward_kinematics(f, d, res.q);
  EXPECT_NEAR(site_position(f, d, f.site_index("left_knee_front")).z(), 0.0, 1e-4);
  EXPECT_TRUE(within_limits(res.q));
}

TEST_F(IkTest, OneSidedPlaneAsInequalityStopsTheHandOnThePlane) {
  // The right palm pulled 20 cm across a one-sided plane that ranks above the pull (session 15:
  // IkOptions::one_sided_band). The solve ends with the palm on the plane, stationary before the
  // iteration cap, and a 1e-9 m shift of the pull's target moves the answer by at most 1e-6 rad.
  forward_kinematics(f, d, f.neutral());
  const Eigen::Vector3d palm = site_position(f, d, f.site_index("right_palm"));
  const Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d on_plane = palm + 0.05 * n;  // the palm starts 5 cm on the free side (normal -n)
  auto solve = [&](double shift, double band) {
    IkConstraint plane = IkConstraint::point_to_plane(f, "right_palm", on_plane, -n, JointSet::chain("right_clavicle"), 0);
    plane.one_sided = true;
    const IkConstraint pull = IkConstraint::point_to_point(f, "right_palm", palm + (0.25 + shift) * n,
                                                           JointSet::chain("right_clavicle"), 1);
    IkOptions opt;
    opt.one_sided_band = band;
    return solve_ik(f, d, f.neutral(), {plane, pull}, opt);
  };
  const IkResult r = solve(0.0, 0.1);
  forward_kinematics(f, d, r.q);
  const double beyond = n.dot(site_position(f, d, f.site_index("right_palm")) - on_plane);
  EXPECT_LE(beyond, 10 * IkOptions{}.tolerance);  // on the plane (the met level may drift to 10x its tolerance)
  EXPECT_GE(beyond, -1e-3);                       // and not held short of it
  EXPECT_LT(r.iterations, IkOptions{}.max_iterations);
  EXPECT_FALSE(r.converged);                      // the pull is not met: it lies beyond the plane
  EXPECT_TRUE(within_limits(r.q));
  for (double shift : {-1e-9, 1e-9}) EXPECT_LE((solve(shift, 0.1).q - r.q).cwiseAbs().maxCoeff(), 1e-6) << shift;
}

TEST_F(IkTest, PrioritiesReachWhileFeetHoldAndBalance) {
  // Level 0: both feet hold, COM stays over the feet. Level 1: the right palm reaches forward and
  // down, further than the arm alone can: the trunk and legs must move, and the feet must not.
  const Eigen::VectorXd q0 = f.neutral();
  const auto support = feet_polygon(q0);
  forward_kinematics(f, d, q0);
  const Eigen::Vector3d goal(0.55, -0.15, 0.6);
  std::vector<IkConstraint> cs = {
      IkConstraint::hold(f, "left_sole", JointSet::chain("pelvis"), 0),
      IkConstraint::hold(f, "left_heel", JointSet::chain("pelvis"), 0),
      IkConstraint::hold(f, "right_sole", JointSet::chain("pelvis"), 0),
      IkConstraint::hold(f, "right_heel", JointSet::chain("pelvis"), 0),
      IkConstraint::balance(support, 0.02, JointSet::all(), 0),
      IkConstraint::point_to_point(f, "right_palm", goal, JointSet::chain("pelvis"), 1),
  };
  std::vector<Eigen::Vector3d> feet;
  for (const char* s : {"left_sole", "left_heel", "right_sole", "right_heel"})
    feet.push_back(site_position(f, d, f.site_index(s)));
  IkOptions opt;
  opt.max_iterations = 300;
  IkResult res = solve_ik(f, d, q0, cs, opt);
  ASSERT_TRUE(res.converged) << "palm residual " << res.residual[5] << " balance " << res.residual[4];
  forward_kinematics(f, d, res.q);
  EXPECT_LT((site_position(f, d, f.site_index("right_palm")) - goal).norm(), 1e-4);
  int k = 0;
  for (const char* s : {"left_sole", "left_heel", "right_sole", "right_heel"})
    EXPECT_LT((site_position(f, d, f.site_index(s)) - feet[k++]).norm(), 1e-4) << s;
  EXPECT_GE(polygon_inside_distance(support, d.com.head<2>()), 0.02 - 1e-4);
  EXPECT_TRUE(within_limits(res.q));
}

TEST_F(IkTest, RegularisedSolveBecomesStationaryWithChainLimitedGoals) {
  // One level, as the motion system builds it: the feet planted (weight 400, every joint: a closed
  // chain through the legs), a pelvis height the legs cannot fully reach, the thorax upright moved
  // by the spine only ("to waist") and the palm ahead moved by the arm only ("to shoulder"). The
  // root's pitch turns the thorax and the arm without their rows seeing it; judged by the plain
  // merit those steps were rejected and the damping swung between 0.1 and 0.9, and a 1e-9 change of
  // the start moved the answer by 0.9 rad. Regularised, the solve must become stationary: another
  // solve from its answer (same reference) stays put, and a 1e-9 change of the start changes the
  // answer by less than 1e-4 rad (measured 1.2e-5: the stall test stops the solve a little early).
  const Eigen::VectorXd q0 = f.neutral();
  forward_kinematics(f, d, q0);
  std::vector<IkConstraint> cs;
  for (const char* s : {"left_sole", "left_heel", "right_sole", "right_heel"})
    cs.push_back(IkConstraint::point_to_point(f, s, site_position(f, d, f.site_index(s)), JointSet::all(), 0, 400.0));
  cs.push_back(IkConstraint::point_to_plane(f, "pelvis", Eigen::Vector3d(0, 0, 0.35), Eigen::Vector3d::UnitZ(),
                                            JointSet::all(), 0));
  cs.push_back(IkConstraint::orientation(f, "thorax_upper", Eigen::Matrix3d::Identity(),
                                         JointSet::chain("lumbar_lower"), 0));
  const Eigen::Vector3d palm = site_position(f, d, f.site_index("right_palm")) + Eigen::Vector3d(0.3, 0.0, 0.1);
  cs.push_back(IkConstraint::point_to_point(f, "right_palm", palm, JointSet::chain("right_upper_arm"), 0));
  IkOptions opt;
  opt.max_iterations = 200;
  opt.regularization = 1e-2;
  opt.step_tolerance = 1e-8;
  opt.reference = q0;
  const IkResult a = solve_ik(f, d, q0, cs, opt);
  EXPECT_LT(a.iterations, opt.max_iterations) << "the solve never became stationary";
  EXPECT_GT(a.residual[4], 0.01) << "the pelvis height is meant to be a compromise";
  EXPECT_TRUE(within_limits(a.q));
  const IkResult again = solve_ik(f, d, a.q, cs, opt);
  EXPECT_LT((again.q - a.q).cwiseAbs().maxCoeff(), 1e-5) << "solving again from the answer moves it";
  Eigen::VectorXd q1 = q0;
  for (Eigen::Index i = 0; i < q1.size(); ++i) q1[i] += i % 2 ? 1e-9 : -1e-9;
  const IkResult b = solve_ik(f, d, q1, cs, opt);
  EXPECT_LT((b.q - a.q).cwiseAbs().maxCoeff(), 1e-4) << "a 1e-9 change of the start changes the answer";
}

TEST_F(IkTest, HigherPriorityWinsAConflict) {
  // Two goals for the same site that cannot both hold: priority 0 is met exactly, priority 1 is not.
  forward_kinematics(f, d, f.neutral());
  const Eigen::Vector3d p = site_position(f, d, f.site_index("right_palm"));
  const Eigen::Vector3d a = p + Eigen::Vector3d(0.1, 0, 0.1), b = p + Eigen::Vector3d(-0.1, 0, 0.2);
  const JointSet js = JointSet::chain("right_clavicle");
  IkResult res = solve_ik(f, d, f.neutral(),
                          {IkConstraint::point_to_point(f, "right_palm", b, js, 1),
                           IkConstraint::point_to_point(f, "right_palm", a, js, 0)});
  EXPECT_FALSE(res.converged);
  EXPECT_LT(res.residual[1], 1e-4);
  EXPECT_GT(res.residual[0], 0.1);
}

TEST_F(IkTest, JointTargetActsOnlyInWhatHigherLevelsLeaveFree) {
  // The right palm is held at level 0 by the right arm chain; a rest pose at level 1 asks for
  // other values of every arm joint. The palm must stay put; the left arm (free) reaches its rest
  // values exactly; the right arm moves only within the palm's null space.
  const Eigen::VectorXd q0 = f.neutral();
  forward_kinematics(f, d, q0);
  const Eigen::Vector3d palm = site_position(f, d, f.site_index("right_palm"));
  Eigen::VectorXd rest = q0;
  std::vector<std::string> dofs;
  for (const char* side : {"left_", "right_"})
    for (const char* j : {"shoulder_flex", "shoulder_abduct", "elbow_flex"}) {
      const std::string name = std::string(side) + j;
      dofs.push_back(name);
      rest[f.dof_index(name)] = 0.6;
    }
  std::vector<IkConstraint> cs = {
      IkConstraint::point_to_point(f, "right_palm", palm, JointSet::chain("right_clavicle"), 0),
      IkConstraint::toward_joints(rest, JointSet::list(dofs), 1)};
  IkResult res = solve_ik(f, d, q0, cs);
  forward_kinematics(f, d, res.q);
  // A met level may absorb drift up to 10x its tolerance while lower levels move (ik.hpp).
  EXPECT_LT((site_position(f, d, f.site_index("right_palm")) - palm).norm(), 10 * IkOptions{}.tolerance);
  for (const char* j : {"left_shoulder_flex", "left_shoulder_abduct", "left_elbow_flex"})
    EXPECT_NEAR(res.q[f.dof_index(j)], 0.6, 1e-3) << j;
  EXPECT_GT(res.residual[1], 0.05);  // the right arm cannot reach its rest values with the palm held
  // Its residual is the 2-norm over the DOFs, in radians.
  EXPECT_NEAR(constraint_residual(f, d, cs[1]), res.residual[1], 1e-12);
  cs[1].joint_target = Eigen::VectorXd::Zero(3);  // not the figure's size
  EXPECT_THROW(solve_ik(f, d, q0, cs), std::invalid_argument);
}

TEST_F(IkTest, JointTargetMovesEvenWhileAHigherLevelIsAnUnmetCompromise) {
  // Level 0 asks the right palm for two points 20 cm apart (a least-squares compromise that is
  // never met); the rest pose at level 1 must still bring the left elbow to its value.
  forward_kinematics(f, d, f.neutral());
  const Eigen::Vector3d p = site_position(f, d, f.site_index("right_palm"));
  const JointSet arm = JointSet::chain("right_clavicle");
  Eigen::VectorXd rest = f.neutral();
  rest[f.dof_index("left_elbow_flex")] = 1.0;
  IkResult res = solve_ik(f, d, f.neutral(),
                          {IkConstraint::point_to_point(f, "right_palm", p + Eigen::Vector3d(0.1, 0, 0), arm, 0),
                           IkConstraint::point_to_point(f, "right_palm", p - Eigen::Vector3d(0.1, 0, 0), arm, 0),
                           IkConstraint::toward_joints(rest, JointSet::list({"left_elbow_flex"}), 1)});
  EXPECT_GT(res.residual[0], 0.05);
  EXPECT_NEAR(res.q[f.dof_index("left_elbow_flex")], 1.0, 1e-3);
}

TEST_F(IkTest, BalanceMovesTheComIntoTheSupport) {
  // Support under the right foot only: the COM must shift right by ~9 cm with the feet free to
  // move (whole body), landing inside the polygon shrunk by the margin.
  forward_kinematics(f, d, f.neutral());
  std::vector<Eigen::Vector2d> pts;
  for (const char* c : {"heel_medial", "heel_lateral", "ball_medial", "ball_lateral"})
    pts.push_back(site_position(f, d, f.site_index(std::string("right_") + c)).head<2>());
  const auto poly = convex_hull_2d(pts);
  ASSERT_LT(polygon_inside_distance(poly, d.com.head<2>()), 0.0);
  std::vector<IkConstraint> cs = {IkConstraint::hold(f, "right_sole", JointSet::chain("pelvis"), 0),
                                  IkConstraint::hold(f, "right_heel", JointSet::chain("pelvis"), 0),
                                  IkConstraint::balance(poly, 0.01, JointSet::all(), 0)};
  IkResult res = solve_ik(f, d, f.neutral(), cs);
  ASSERT_TRUE(res.converged) << res.residual[2];
  forward_kinematics(f, d, res.q);
  EXPECT_GE(polygon_inside_distance(poly, d.com.head<2>()), 0.01 - 1e-4);
}

// The trust region's lever arm of each DOF, written out here: the largest distance of a site or a
// segment origin below the DOF from its axis, 1 for a prismatic DOF (IkOptions::max_site_travel).
std::vector<double> lever_arms(const Figure& f, const KinematicsData& d) {
  std::vector<double> lever(static_cast<std::size_t>(f.dof_count()), 0.0);
  std::vector<std::pair<int, Eigen::Vector3d>> points;
  for (const Site& s : f.sites) points.emplace_back(s.segment, d.world[s.segment] * s.position);
  for (int s = 0; s < f.segment_count(); ++s) points.emplace_back(s, d.world[s].translation());
  for (const auto& [segment, p] : points)
    for (int s = segment; s >= 0; s = f.segments[s].parent)
      for (int i = 0; i < f.segments[s].dof_count(); ++i) {
        const int dof = f.segments[s].first_dof + i;
        const bool prismatic = f.segments[s].joint.dofs[i].type == Dof::Type::Prismatic;
        const double r = prismatic ? 1.0 : d.axis[dof].cross(p - d.anchor[dof]).norm();
        lever[dof] = std::max(lever[dof], r);
      }
  return lever;
}

TEST_F(IkTest, TrustRegionBoundsASolveDrivenToAnUnreachableGoal) {
  // The right palm pulled to a point 2 m ahead, the arm chain only: unbounded the palm goes 0.3 m or
  // more; with max_site_travel = 5 cm no DOF moves more than 5 cm over its lever arm, no site
  // (fingertips included) more than 5 cm, and the palm still closes in on the goal by nearly what
  // the bound allows (3.5-5 cm; measured 3.97: the fingertips, farther out, reach the bound first).
  const Eigen::VectorXd q0 = f.neutral();
  forward_kinematics(f, d, q0);
  const int palm = f.site_index("right_palm");
  const Eigen::Vector3d goal = site_position(f, d, palm) + Eigen::Vector3d(2.0, 0.0, 0.0);
  const std::vector<double> lever = lever_arms(f, d);
  std::vector<Eigen::Vector3d> sites0;
  for (int s = 0; s < static_cast<int>(f.sites.size()); ++s) sites0.push_back(site_position(f, d, s));
  const std::vector<IkConstraint> cs = {IkConstraint::point_to_point(f, "right_palm", goal, JointSet::chain("right_clavicle"))};
  IkOptions opt;
  opt.max_iterations = 100;
  const IkResult free_solve = solve_ik(f, d, q0, cs, opt);
  opt.max_site_travel = 0.05;
  const IkResult r = solve_ik(f, d, q0, cs, opt);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(2.0 - free_solve.residual[0], 0.3) << "unbounded, the palm should go much farther";
  EXPECT_TRUE(within_limits(r.q));
  for (int i = 0; i < f.dof_count(); ++i) {
    const double moved = std::abs(r.q[i] - q0[i]);
    ASSERT_GT(lever[i] + (moved == 0.0), 0.0) << f.dof_names()[i];
    if (moved == 0.0) continue;
    EXPECT_LE(moved, 0.05 / lever[i] * (1.0 + 1e-12)) << f.dof_names()[i];
  }
  forward_kinematics(f, d, r.q);
  double farthest = 0.0;
  for (int s = 0; s < static_cast<int>(f.sites.size()); ++s)
    farthest = std::max(farthest, (site_position(f, d, s) - sites0[static_cast<std::size_t>(s)]).norm());
  EXPECT_LE(farthest, 0.05 * 1.001);
  const double gained = 2.0 - r.residual[0];
  EXPECT_GT(gained, 0.035);
  EXPECT_LE(gained, 0.05 * 1.001);
  EXPECT_NEAR(r.residual[0], (site_position(f, d, palm) - goal).norm(), 1e-12);
  EXPECT_TRUE(r.bounded);
  EXPECT_FALSE(free_solve.bounded);
}

TEST_F(IkTest, TrustRegionWidensSoThatBalanceHolds) {
  // Standing, the feet held, the support moved 8 cm forward of the feet: the COM must go about
  // 3 cm forward, six times what a 5 mm trust region allows. The region widens until the balance
  // holds (the COM no more than half the margin outside the shrunk polygon), and the feet stay.
  const Eigen::VectorXd q0 = f.neutral();
  std::vector<Eigen::Vector2d> support = feet_polygon(q0);
  for (Eigen::Vector2d& v : support) v.x() += 0.08;
  forward_kinematics(f, d, q0);
  const Eigen::Vector2d com0 = d.com.head<2>();
  const double margin = 0.01;
  ASSERT_LT(polygon_inside_distance(support, com0), margin - 0.025) << "the COM should start well outside";
  std::vector<IkConstraint> cs;
  std::vector<Eigen::Vector3d> feet;
  for (const char* s : {"left_sole", "left_heel", "right_sole", "right_heel"}) {
    cs.push_back(IkConstraint::hold(f, s, JointSet::all(), 0, 400.0));
    feet.push_back(site_position(f, d, f.site_index(s)));
  }
  cs.push_back(IkConstraint::balance(support, margin, JointSet::all(), 0, 400.0));
  IkOptions opt;
  opt.max_iterations = 100;
  const IkResult unbounded = solve_ik(f, d, q0, cs, opt);
  ASSERT_LE(unbounded.residual[4], 1e-3) << "unbounded, the balance should hold";
  opt.max_site_travel = 0.005;
  const IkResult r = solve_ik(f, d, q0, cs, opt);
  EXPECT_LE(r.residual[4], 0.5 * margin);
  forward_kinematics(f, d, r.q);
  EXPECT_GE(polygon_inside_distance(support, d.com.head<2>()), 0.5 * margin - 1e-9);
  EXPECT_GT((d.com.head<2>() - com0).norm(), 0.02);
  for (std::size_t k = 0; k < feet.size(); ++k)
    EXPECT_LT((site_position(f, d, f.site_index(cs[k].name.substr(0, cs[k].name.find(' ')))) - feet[k]).norm(), 1e-3);
  EXPECT_TRUE(within_limits(r.q));
}

TEST_F(IkTest, TrustRegionOffIsTheUnboundedSolve) {
  // max_site_travel = 0 (the default) and a bound no solve reaches give the same answer, bit for bit.
  const Eigen::VectorXd q0 = f.neutral();
  forward_kinematics(f, d, q0);
  const Eigen::Vector3d goal = site_position(f, d, f.site_index("right_palm")) + Eigen::Vector3d(0.2, 0.1, 0.1);
  const std::vector<IkConstraint> cs = {IkConstraint::point_to_point(f, "right_palm", goal, JointSet::chain("lumbar_lower"))};
  IkOptions opt;
  const IkResult a = solve_ik(f, d, q0, cs, opt);
  opt.max_site_travel = 100.0;
  const IkResult b = solve_ik(f, d, q0, cs, opt);
  ASSERT_TRUE(a.converged);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ((a.q - b.q).cwiseAbs().maxCoeff(), 0.0);
}

TEST_F(IkTest, TrustRegionKeepsTheUnboundedAnswerWhenItIsWithinTheTravel) {
  // The region is applied only when the unbounded answer moves a site farther than the travel
  // (session 14: the bounded solve costs 2-3x per frame). A travel just above the unbounded
  // answer's farthest site move gives that answer bit for bit, reported unbounded; half of it
  // bounds the answer: no site farther, the palm no nearer the goal than the travel allows.
  const Eigen::VectorXd q0 = f.neutral();
  forward_kinematics(f, d, q0);
  std::vector<Eigen::Vector3d> sites0;
  site_positions(f, d, sites0);
  const Eigen::Vector3d goal = site_position(f, d, f.site_index("right_palm")) + Eigen::Vector3d(0.15, 0.05, 0.1);
  const std::vector<IkConstraint> cs = {IkConstraint::point_to_point(f, "right_palm", goal, JointSet::chain("lumbar_lower"))};
  auto goal_distance = [&](const Eigen::VectorXd& q) {
    forward_kinematics(f, d, q);
    return (site_position(f, d, f.site_index("right_palm")) - goal).norm();
  };
  IkOptions opt;
  const IkResult a = solve_ik(f, d, q0, cs, opt);
  ASSERT_TRUE(a.converged);
  EXPECT_FALSE(a.bounded);
  forward_kinematics(f, d, a.q);
  const double far = largest_site_move(f, d, sites0);  // d: the FK of a.q
  ASSERT_GT(far, 0.1);
  opt.max_site_travel = far * 1.0005;
  const IkResult b = solve_ik(f, d, q0, cs, opt);
  EXPECT_FALSE(b.bounded);
  EXPECT_EQ((a.q - b.q).cwiseAbs().maxCoeff(), 0.0);
  opt.max_site_travel = 0.5 * far;
  const IkResult c = solve_ik(f, d, q0, cs, opt);
  EXPECT_TRUE(c.bounded);
  forward_kinematics(f, d, c.q);
  EXPECT_LE(largest_site_move(f, d, sites0), 0.5 * far * 1.001);
  EXPECT_GE(c.residual[0], goal_distance(q0) - 0.5 * far * 1.001);
  EXPECT_FALSE(c.converged);
  EXPECT_TRUE(within_limits(c.q));
}

TEST_F(IkTest, TrustPursuitScalesTheUnboundedAnswerAndRestoresTheSupports) {
  // IkOptions::trust_pursuit (session 16): standing, the feet held and balance at priority 0
  // (supports), the right palm pulled 1 m ahead and down by the whole body at priority 1. With a
  // 4 cm travel the answer heads where the unbounded one goes (the palm nearer the goal by most of
  // the travel), moves no site farther than the travel, and the feet and balance are restored on
  // it (the scaled pose alone leaves the feet off their holds by more than the tolerance).
  const Eigen::VectorXd q0 = f.neutral();
  forward_kinematics(f, d, q0);
  std::vector<Eigen::Vector3d> sites0;
  site_positions(f, d, sites0);
  const std::vector<Eigen::Vector2d> support = feet_polygon(q0);
  std::vector<IkConstraint> cs;
  std::vector<Eigen::Vector3d> feet;
  for (const char* s : {"left_sole", "left_heel", "right_sole", "right_heel"}) {
    cs.push_back(IkConstraint::hold(f, s, JointSet::all(), 0, 400.0));
    cs.back().is_support = true;
    feet.push_back(site_position(f, d, f.site_index(s)));
  }
  cs.push_back(IkConstraint::balance(support, 0.01, JointSet::all(), 0, 400.0));
  cs.back().is_support = true;
  const Eigen::Vector3d palm0 = site_position(f, d, f.site_index("right_palm"));
  const Eigen::Vector3d goal = palm0 + Eigen::Vector3d(1.0, 0.0, -0.6);
  cs.push_back(IkConstraint::point_to_point(f, "right_palm", goal, JointSet::all(), 1));
  IkOptions opt;
  const IkResult unbounded = solve_ik(f, d, q0, cs, opt);
  forward_kinematics(f, d, unbounded.q);
  const Eigen::Vector3d toward = (site_position(f, d, f.site_index("right_palm")) - palm0).normalized();
  ASSERT_GT(largest_site_move(f, d, sites0), 0.2);
  opt.max_site_travel = 0.04;
  opt.trust_pursuit = true;
  const IkResult r = solve_ik(f, d, q0, cs, opt);
  EXPECT_TRUE(r.bounded);
  EXPECT_TRUE(within_limits(r.q));
  forward_kinematics(f, d, r.q);
  EXPECT_LE(largest_site_move(f, d, sites0), 0.04 * 1.001);
  for (std::size_t k = 0; k < feet.size(); ++k) {
    EXPECT_LE(r.residual[k], 1e-4) << cs[k].name;
    EXPECT_NEAR(r.residual[k], (site_position(f, d, f.site_index(cs[k].name.substr(0, cs[k].name.find(' ')))) - feet[k]).norm(), 1e-12);
  }
  EXPECT_LE(r.residual[4], 1e-4);
  const Eigen::Vector3d palm = site_position(f, d, f.site_index("right_palm"));
  EXPECT_GT((goal - palm0).norm() - r.residual[5], 0.02) << "the palm should close in by most of the travel";
  EXPECT_GT((palm - palm0).normalized().dot(toward), 0.9) << "the palm should head where the unbounded answer goes";
  // The scaled pose without its restore: the holds off by more than their tolerance.
  const double s = 0.04 / [&] {
    forward_kinematics(f, d, unbounded.q);
    return largest_site_move(f, d, sites0);
  }();
  forward_kinematics(f, d, q0 + s * (unbounded.q - q0));
  double worst = 0.0;
  for (std::size_t k = 0; k < feet.size(); ++k)
    worst = std::max(worst, (site_position(f, d, f.site_index(cs[k].name.substr(0, cs[k].name.find(' ')))) - feet[k]).norm());
  EXPECT_GT(worst, 1e-4) << "the scaled pose should need its supports restored (else this test shows nothing)";
}

TEST_F(IkTest, FreeDofsRestrictEveryConstraint) {
  std::vector<bool> free(f.dof_count(), false);
  free[f.dof_index("right_elbow_flex")] = true;
  forward_kinematics(f, d, f.neutral());
  const Eigen::Vector3d goal = site_position(f, d, f.site_index("right_palm")) + Eigen::Vector3d(0.2, 0, 0.1);
  IkResult res = solve_ik(f, d, f.neutral(), {IkConstraint::point_to_point(f, "right_palm", goal)}, {}, &free);
  for (int i = 0; i < f.dof_count(); ++i)
    if (i != f.dof_index("right_elbow_flex")) {
      EXPECT_EQ(res.q[i], f.neutral()[i]);
    }
  EXPECT_NE(res.q[f.dof_index("right_elbow_flex")], 0.0);
}

TEST_F(IkTest, BadConstraintsAreRejected) {
  EXPECT_THROW(IkConstraint::point_to_point(f, "no_such_site", Eigen::Vector3d::Zero()), std::out_of_range);
  IkConstraint c = IkConstraint::point_to_point(f, "right_palm", Eigen::Vector3d::Zero(), JointSet::chain("left_thigh"));
  EXPECT_THROW(solve_ik(f, d, f.neutral(), {c}), std::invalid_argument);  // not an ancestor
  c.joints = JointSet::list({"no_such_dof"});
  EXPECT_THROW(solve_ik(f, d, f.neutral(), {c}), std::invalid_argument);
}

TEST_F(IkTest, RandomStartsAndGoalsStayWithinLimitsAndBudget) {
  // From random poses, reach random goals (some unreachable) with the whole body while a foot
  // holds: the solver always stops within the budget, within the limits, and never ends worse
  // than it started on the top priority.
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  IkOptions opt;
  opt.max_iterations = 50;
  for (int t = 0; t < 25; ++t) {
    Eigen::VectorXd q0 = test::random_pose(f, rng, 0.2);
    q0 = f.neutral() + 0.3 * (q0 - f.neutral());
    const Eigen::Vector3d goal(u(rng) * 1.5, u(rng) * 1.5, 1.0 + u(rng));
    std::vector<IkConstraint> cs = {IkConstraint::hold(f, "left_sole", JointSet::chain("pelvis"), 0),
                                    IkConstraint::point_to_point(f, "right_index_tip", goal, JointSet::chain("pelvis"), 1)};
    IkResult res = solve_ik(f, d, q0, cs, opt);
    EXPECT_LE(res.iterations, opt.max_iterations);
    EXPECT_TRUE(within_limits(res.q));
    EXPECT_LT(res.residual[0], 1e-3) << "trial " << t;
    forward_kinematics(f, d, q0);
    const double start = (site_position(f, d, f.site_index("right_index_tip")) - goal).norm();
    EXPECT_LE(res.residual[1], start + 1e-9) << "trial " << t;
  }
}

TEST(ConvexHull2d, HullAndInsideDistance) {
  auto h = convex_hull_2d({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.2, 0.8}});
  ASSERT_EQ(h.size(), 4u);
  EXPECT_NEAR(polygon_inside_distance(h, {0.5, 0.5}), 0.5, 1e-12);
  EXPECT_NEAR(polygon_inside_distance(h, {0.9, 0.5}), 0.1, 1e-12);
  EXPECT_NEAR(polygon_inside_distance(h, {2.0, 0.5}), -1.0, 1e-12);
  EXPECT_NEAR(polygon_inside_distance(h, {2.0, 2.0}), -std::sqrt(2.0), 1e-12);
}

}  // namespace
}  // namespace posture

// The collision filter's repeated-frame memo reuses an answer only when every constraint of the
// frame compares equal to the remembered one: each field, changed alone, must make them unequal.
namespace posture {
namespace {
TEST(IkConstraintEquality, EveryFieldChangedAloneMakesThemUnequal) {
  IkConstraint base;
  base.name = "reach";
  base.point.segment = 3;
  base.point.local = {0.1, 0.0, 0.0};
  base.target = {0.5, 0.2, 1.0};
  base.support = {{0.0, 0.0}, {0.2, 0.0}, {0.1, 0.2}};
  base.joint_target = Eigen::VectorXd::Zero(5);
  base.joints = JointSet::chain("left_upper_arm");
  const IkConstraint copy = base;
  EXPECT_TRUE(copy == base);

  const std::vector<std::pair<const char*, void (*)(IkConstraint&)>> changes = {
      {"type", [](IkConstraint& c) { c.type = IkConstraint::Type::Hold; }},
      {"name", [](IkConstraint& c) { c.name += "x"; }},
      {"point.segment", [](IkConstraint& c) { c.point.segment = 4; }},
      {"point.local", [](IkConstraint& c) { c.point.local.z() = 1e-12; }},
      {"target", [](IkConstraint& c) { c.target.x() += 1e-12; }},
      {"normal", [](IkConstraint& c) { c.normal = Eigen::Vector3d::UnitX(); }},
      {"one_sided", [](IkConstraint& c) { c.one_sided = true; }},
      {"rotation", [](IkConstraint& c) { c.rotation(0, 1) = 1e-9; }},
      {"axes", [](IkConstraint& c) { c.axes = Eigen::Vector3i(0, 0, 1); }},
      {"support vertex", [](IkConstraint& c) { c.support[1].y() = 1e-9; }},
      {"support size", [](IkConstraint& c) { c.support.pop_back(); }},
      {"margin", [](IkConstraint& c) { c.margin = 0.01; }},
      {"hold_start", [](IkConstraint& c) { c.hold_start = false; }},
      {"joint_target value", [](IkConstraint& c) { c.joint_target[2] = 1e-9; }},
      {"joint_target size", [](IkConstraint& c) { c.joint_target = Eigen::VectorXd::Zero(6); }},
      {"joint_target empty", [](IkConstraint& c) { c.joint_target.resize(0); }},
      {"weight", [](IkConstraint& c) { c.weight = 2.0; }},
      {"priority", [](IkConstraint& c) { c.priority = 1; }},
      {"joints.kind", [](IkConstraint& c) { c.joints.kind = JointSet::Kind::All; }},
      {"joints.up_to", [](IkConstraint& c) { c.joints.up_to = "lumbar_lower"; }},
      {"joints.dofs", [](IkConstraint& c) { c.joints.dofs = {"left_elbow_flex"}; }},
      {"tolerance", [](IkConstraint& c) { c.tolerance = 1e-3; }},
      {"is_support", [](IkConstraint& c) { c.is_support = true; }},
      {"NaN margin", [](IkConstraint& c) { c.margin = std::numeric_limits<double>::quiet_NaN(); }},
  };
  for (const auto& [field, change] : changes) {
    IkConstraint c = base;
    change(c);
    EXPECT_FALSE(c == base) << field;
    EXPECT_FALSE(base == c) << field;
  }
}
}  // namespace
}  // namespace posture
