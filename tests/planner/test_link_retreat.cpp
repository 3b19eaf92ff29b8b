// link_retreat.hpp: the effector's link joint, its straight-line directions (checked by forward
// kinematics, an independent oracle of the damped least-squares solve) and the retreat along it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "posture/kinematics.hpp"
#include "posture/link_retreat.hpp"

using namespace posture;

namespace {

struct Arm {
  Figure figure = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  std::vector<int> dofs;
  Eigen::VectorXd q = figure.neutral();
  Eigen::VectorXd x;
  int palm = figure.site_index("right_palm");
  explicit Arm(std::vector<std::string> names = {"right_shoulder_flex", "right_shoulder_abduct", "right_shoulder_rotate",
                                                 "right_elbow_flex"}) {
    for (const auto& n : names) dofs.push_back(figure.dof_id(n));
    x.resize(Eigen::Index(dofs.size()));
    // A bent arm reaching forward (away from the joint limits and singular poses).
    const double values[] = {0.9, 0.3, 0.2, 1.1, 0.3, 0.1};
    for (std::size_t i = 0; i < dofs.size(); ++i) x[Eigen::Index(i)] = values[i];
  }
  Eigen::Vector3d point(const Eigen::VectorXd& state, int segment, const Eigen::Vector3d& local) const {
    Eigen::VectorXd full = q;
    for (std::size_t i = 0; i < dofs.size(); ++i) full[dofs[i]] = state[Eigen::Index(i)];
    KinematicsData kd(figure);
    forward_kinematics(figure, kd, full);
    return world_point(kd, segment, local);
  }
  Eigen::Vector3d palm_at(const Eigen::VectorXd& state) const {
    const Site& s = figure.sites[std::size_t(palm)];
    return point(state, s.segment, s.position);
  }
};

// The unit vector of a small motion of a point, by finite differences along dir.
Eigen::Vector3d moved(const std::function<Eigen::Vector3d(const Eigen::VectorXd&)>& at, const Eigen::VectorXd& x,
                      const Eigen::VectorXd& dir) {
  const double h = 1e-6 / dir.lpNorm<Eigen::Infinity>();
  return (at(x + h * dir) - at(x - h * dir)).normalized();
}

}  // namespace

TEST(LinkRetreat, LinkJointIsTheNearestJointTheMovingDofsTurn) {
  Arm arm;
  const Figure& f = arm.figure;
  // Wrist frozen: the palm's link runs to the elbow (the forearm's joint).
  EXPECT_EQ(link_joint_segment(f, arm.palm, arm.dofs), f.segment("right_forearm"));
  // With the wrist moving, to the wrist (the hand's own joint).
  std::vector<int> with_wrist = arm.dofs;
  with_wrist.push_back(f.dof_id("right_wrist_flex"));
  EXPECT_EQ(link_joint_segment(f, arm.palm, with_wrist), f.segment("right_hand"));
  // Only the shoulder: the upper arm's joint.
  EXPECT_EQ(link_joint_segment(f, arm.palm, {f.dof_id("right_shoulder_flex")}), f.segment("right_upper_arm"));
  // Nothing that moves the palm: none, and LinkLines refuses it.
  const std::vector<int> legs = {f.dof_id("left_knee_flex")};
  EXPECT_EQ(link_joint_segment(f, arm.palm, legs), -1);
  EXPECT_THROW(LinkLines(f, arm.q, legs, arm.palm), std::invalid_argument);
  EXPECT_THROW(LinkLines(f, arm.q, arm.dofs, arm.palm, std::nullopt, f.segment("left_hand")), std::invalid_argument);
  EXPECT_THROW(link_joint_segment(f, int(f.sites.size()), arm.dofs), std::out_of_range);
}

TEST(LinkRetreat, DirectionsMoveThePalmAlongItsForearmAndTowardsTheTarget) {
  Arm arm;
  const Figure& f = arm.figure;
  const int forearm = f.segment("right_forearm");
  const Eigen::Vector3d target(0.5, -0.4, 1.0);
  LinkLines lines(f, arm.q, arm.dofs, arm.palm, target);
  ASSERT_EQ(lines.joint_segment(), forearm);
  const Eigen::Vector3d palm = arm.palm_at(arm.x), elbow = arm.point(arm.x, forearm, Eigen::Vector3d::Zero());
  const Eigen::Vector3d axis = (elbow - palm).normalized();
  auto palm_of = [&](const Eigen::VectorXd& s) { return arm.palm_at(s); };
  auto elbow_of = [&](const Eigen::VectorXd& s) { return arm.point(s, forearm, Eigen::Vector3d::Zero()); };
  const std::vector<Eigen::VectorXd> dirs = lines.all(arm.x);
  ASSERT_EQ(dirs.size(), 5u);
  EXPECT_TRUE(lines.out(arm.x).isApprox(dirs[0], 1e-12));
  // Four arm DOFs, a 3-D task: the damped solve (λ = 0.05) moves the palm along the line to within ~3°.
  EXPECT_GT(moved(palm_of, arm.x, dirs[0]).dot(axis), 0.998);
  EXPECT_GT(moved(palm_of, arm.x, dirs[2]).dot(-axis), 0.998);
  // With the elbow following, both points move along the axis (6 rows, 4 DOFs: a compromise, but
  // both well along it: the forearm is drawn out as a whole).
  EXPECT_GT(moved(palm_of, arm.x, dirs[1]).dot(axis), 0.95);
  EXPECT_GT(moved(elbow_of, arm.x, dirs[1]).dot(axis), 0.8);
  EXPECT_GT(moved(palm_of, arm.x, dirs[3]).dot(-axis), 0.95);
  EXPECT_GT(moved(palm_of, arm.x, dirs[4]).dot((target - palm).normalized()), 0.998);
  // No target: four directions.
  LinkLines no_target(f, arm.q, arm.dofs, arm.palm);
  EXPECT_EQ(no_target.all(arm.x).size(), 4u);
}

TEST(LinkRetreat, RetreatStepsOutUntilTheNextPoseIsRefused) {
  Arm arm;
  const Figure& f = arm.figure;
  LinkLines lines(f, arm.q, arm.dofs, arm.palm);
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(arm.x.size(), -3.0), upper = Eigen::VectorXd::Constant(arm.x.size(), 3.0);
  const Eigen::Vector3d palm0 = arm.palm_at(arm.x);
  const Eigen::Vector3d elbow0 = arm.point(arm.x, f.segment("right_forearm"), Eigen::Vector3d::Zero());
  const Eigen::Vector3d axis = (elbow0 - palm0).normalized();
  // A wall across the forearm 8 cm behind the palm: free while the palm has moved less than 8 cm
  // along the start's axis.
  int checks = 0;
  auto valid = [&](const Eigen::VectorXd& y) {
    ++checks;
    return (arm.palm_at(y) - palm0).dot(axis) < 0.08;
  };
  const std::vector<Eigen::VectorXd> out = link_retreat(lines, lower, upper, arm.x, valid);
  ASSERT_GT(out.size(), 3u);
  ASSERT_LT(out.size(), 150u);
  EXPECT_EQ(checks, int(out.size()) + 1);  // every state checked, the refused one last
  Eigen::VectorXd prev = arm.x;
  double along = 0.0;
  for (const Eigen::VectorXd& y : out) {
    EXPECT_NEAR((y - prev).lpNorm<Eigen::Infinity>(), 0.01, 1e-12);  // steps of 0.01 rad (max-norm)
    const double a = (arm.palm_at(y) - palm0).dot(axis);
    EXPECT_GT(a, along);  // the palm keeps moving out
    along = a;
    prev = y;
  }
  EXPECT_LT(along, 0.08);
  // One more step would have crossed the wall: the retreat stopped at it, not before.
  const Eigen::VectorXd dir = lines.out(out.back());
  EXPECT_GE((arm.palm_at(out.back() + dir * (0.01 / dir.lpNorm<Eigen::Infinity>())) - palm0).dot(axis), 0.08);
  // The step count and the bounds end it too.
  EXPECT_EQ(link_retreat(lines, lower, upper, arm.x, [](const Eigen::VectorXd&) { return true; }, {}, {0.01, 7}).size(), 7u);
  const Eigen::VectorXd tight_upper = arm.x.array() + 0.035;
  const Eigen::VectorXd tight_lower = arm.x.array() - 0.035;
  const auto bounded = link_retreat(lines, tight_lower, tight_upper, arm.x, [](const Eigen::VectorXd&) { return true; });
  ASSERT_GE(bounded.size(), 3u);  // three steps of 0.01 stay within 0.035
  ASSERT_LT(bounded.size(), 150u);
  for (const Eigen::VectorXd& y : bounded)
    EXPECT_TRUE((y.array() >= tight_lower.array()).all() && (y.array() <= tight_upper.array()).all());
  const Eigen::VectorXd bd = lines.out(bounded.back());
  const Eigen::VectorXd past = bounded.back() + bd * (0.01 / bd.lpNorm<Eigen::Infinity>());
  EXPECT_TRUE((past.array() < tight_lower.array()).any() || (past.array() > tight_upper.array()).any());
  // `more` says no: no check at all.
  checks = 0;
  EXPECT_TRUE(link_retreat(lines, lower, upper, arm.x, valid, [] { return false; }).empty());
  EXPECT_EQ(checks, 0);
}

// The lines place only the site's chain below its highest moving joint and compute only the
// moving DOFs' Jacobian columns (session 16): the directions must be those of the whole figure's
// forward kinematics and point_jacobian, to the bit, at states visited in any order, with the
// shoulder, elbow and pronation moving and with the spine too (a moving joint above the arm).
TEST(LinkRetreat, ChainOnlyLinesAreTheWholeFiguresToTheBit) {
  const Figure figure = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const int palm = figure.site_index("right_palm");
  auto damped = [](const Eigen::MatrixXd& j, const Eigen::VectorXd& v) {  // link_retreat.cpp's solve
    const Eigen::MatrixXd a = j * j.transpose() + 0.05 * 0.05 * Eigen::MatrixXd::Identity(j.rows(), j.rows());
    return Eigen::VectorXd(j.transpose() * a.ldlt().solve(v));
  };
  for (const std::vector<std::string>& names :
       {std::vector<std::string>{"right_shoulder_flex", "right_shoulder_abduct", "right_shoulder_rotate", "right_elbow_flex",
                                 "right_forearm_pronate"},
        std::vector<std::string>{"lumbar_lower_flex", "right_shoulder_flex", "right_shoulder_abduct", "right_elbow_flex",
                                 "right_wrist_flex"}}) {
    std::vector<int> dofs;
    for (const auto& n : names) dofs.push_back(figure.dof_id(n));
    Eigen::VectorXd base = figure.neutral();
    base[figure.dof_id("thorax_lower_twist")] = 0.2;  // a frozen joint off neutral above the arm
    const Eigen::Vector3d target(0.45, -0.35, 1.1);
    LinkLines lines(figure, base, dofs, palm, target);
    const int joint = lines.joint_segment();
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    KinematicsData kd(figure);
    int compared = 0;
    for (int trial = 0; trial < 200; ++trial) {
      Eigen::VectorXd x(Eigen::Index(dofs.size()));
      for (std::size_t i = 0; i < dofs.size(); ++i)
        x[Eigen::Index(i)] = figure.q_min()[dofs[i]] + u(rng) * (figure.q_max()[dofs[i]] - figure.q_min()[dofs[i]]);
      // The reference: the whole figure placed, the Jacobians' columns picked from the full ones.
      forward_kinematics(figure, kd, lines.full(x));
      const Site& site = figure.sites[std::size_t(palm)];
      const Eigen::Vector3d effector = world_point(kd, site.segment, site.position);
      const Eigen::Vector3d joint_at = world_point(kd, joint, Eigen::Vector3d::Zero());
      const Eigen::Matrix3Xd je_full = point_jacobian(figure, kd, site.segment, site.position);
      const Eigen::Matrix3Xd jj_full = point_jacobian(figure, kd, joint, Eigen::Vector3d::Zero());
      Eigen::Matrix3Xd je(3, Eigen::Index(dofs.size())), jj(3, Eigen::Index(dofs.size()));
      for (std::size_t i = 0; i < dofs.size(); ++i) {
        je.col(Eigen::Index(i)) = je_full.col(dofs[i]);
        jj.col(Eigen::Index(i)) = jj_full.col(dofs[i]);
      }
      Eigen::MatrixXd both(6, je.cols());
      both << je, 0.7 * jj;
      const Eigen::Vector3d axis = (joint_at - effector).normalized();
      std::vector<Eigen::VectorXd> expected;
      for (double sign : {1.0, -1.0}) {
        expected.push_back(damped(je, sign * axis));
        Eigen::VectorXd v(6);
        v << sign * axis, 0.7 * sign * axis;
        expected.push_back(damped(both, v));
      }
      expected.push_back(damped(je, (target - effector).normalized()));
      const std::vector<Eigen::VectorXd> got = lines.all(x);
      ASSERT_EQ(got.size(), expected.size());
      for (std::size_t k = 0; k < got.size(); ++k) {
        ASSERT_EQ(got[k].size(), expected[k].size());
        for (Eigen::Index i = 0; i < got[k].size(); ++i)
          ASSERT_EQ(got[k][i], expected[k][i]) << names[0] << " trial " << trial << " direction " << k;
        ++compared;
      }
      const Eigen::VectorXd out = lines.out(x);
      for (Eigen::Index i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], expected[0][i]);
    }
    EXPECT_EQ(compared, 1000);
  }
}
