// The IK's inner step (PrioritizedStep: row-space damped least squares per priority level, null
// spaces by Gram-Schmidt, cached Gram matrices, pinned limits) against a straightforward reference
// written here: n x n damped normal equations per level, the null-space projector of the levels
// above from an SVD, and the same pin-and-re-solve rule for the limits.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "posture/prioritized_step.hpp"

namespace posture {
namespace {

struct Problem {
  Eigen::Index k = 0;
  std::vector<Eigen::MatrixXd> J;
  std::vector<Eigen::VectorXd> e;
  Eigen::VectorXd base, lo, hi;
  double mu = 0.0;         // the prior on the last level (0: none)
  Eigen::VectorXd target;  // its target, within the limits
};

// The reference: for each round, level l solves (Jt^T Jt + lambda2 I) x = Jt^T (e - J dq) with
// Jt = J_pinned P, P the projector onto the null space of the pinned rows of the levels above.
// With a prior, the last level solves (Jt^T Jt + (lambda2 + mu) I) x = Jt^T (e - J dq) + mu P d,
// d = target - base - dq (0 on pinned columns): the minimiser over the null space of
// |Jt x - r|^2 + lambda2 |x|^2 + mu |x - d|^2.
Eigen::VectorXd reference_step(const Problem& p, double lambda2, std::size_t level_limit, bool* limits_met) {
  const Eigen::Index k = p.k;
  std::vector<bool> locked(static_cast<std::size_t>(k), false);
  Eigen::VectorXd fixed = Eigen::VectorXd::Zero(k), dq;
  bool changed = true;
  for (int round = 0; round < 6 && changed; ++round) {
    dq = fixed;
    Eigen::MatrixXd above(0, k);
    for (std::size_t l = 0; l < p.J.size() && l < level_limit; ++l) {
      if (p.J[l].rows() == 0) continue;
      Eigen::MatrixXd Jm = p.J[l];
      for (Eigen::Index j = 0; j < k; ++j)
        if (locked[static_cast<std::size_t>(j)]) Jm.col(j).setZero();
      Eigen::MatrixXd P = Eigen::MatrixXd::Identity(k, k);
      if (above.rows() > 0) {
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(above, Eigen::ComputeFullV);
        const double tol = 1e-8 * svd.singularValues()[0];
        for (Eigen::Index i = 0; i < svd.singularValues().size(); ++i)
          if (svd.singularValues()[i] > tol) P -= svd.matrixV().col(i) * svd.matrixV().col(i).transpose();
      }
      const Eigen::MatrixXd Jt = Jm * P;
      const Eigen::VectorXd r = p.e[l] - p.J[l] * dq;
      Eigen::MatrixXd N = Jt.transpose() * Jt;
      const bool prior = p.mu > 0.0 && l + 1 == p.J.size();
      N.diagonal().array() += lambda2 + (prior ? p.mu : 0.0);
      Eigen::VectorXd rhs = Jt.transpose() * r;
      if (prior) {
        Eigen::VectorXd d = p.target - p.base - dq;
        for (Eigen::Index j = 0; j < k; ++j)
          if (locked[static_cast<std::size_t>(j)]) d[j] = 0.0;
        rhs += p.mu * (P * d);
      }
      dq += N.ldlt().solve(rhs);
      Eigen::MatrixXd grown(above.rows() + Jm.rows(), k);
      grown << above, Jm;
      above = grown;
    }
    changed = false;
    for (Eigen::Index j = 0; j < k; ++j) {
      if (locked[static_cast<std::size_t>(j)]) continue;
      const double to = p.base[j] + dq[j];
      if (to > p.hi[j] + 1e-12 || to < p.lo[j] - 1e-12) {
        locked[static_cast<std::size_t>(j)] = true;
        fixed[j] = (to > p.hi[j] ? p.hi[j] : p.lo[j]) - p.base[j];
        changed = true;
      }
    }
  }
  *limits_met = !changed;
  return dq;
}

// Random levels over k columns: sparse rows (each "constraint" moves a random subset of the
// columns, like a joint chain), some level rows copied from a level above (a conflict the null
// space must drop), values near the limits so that pins happen.
Problem random_problem(std::mt19937& rng) {
  std::uniform_int_distribution<int> cols(8, 40), nlev(1, 3), rows(1, 7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  Problem p;
  p.k = cols(rng);
  const int levels = nlev(rng);
  for (int l = 0; l < levels; ++l) {
    const int m = std::min<int>(rows(rng), static_cast<int>(p.k) / 2);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, p.k);
    for (int r = 0; r < m; ++r) {
      if (l > 0 && unit(rng) < 0.15) {  // a row the level above already holds
        J.row(r) = p.J[0].row(std::uniform_int_distribution<int>(0, static_cast<int>(p.J[0].rows()) - 1)(rng));
        continue;
      }
      const double density = 0.3 + 0.7 * unit(rng);
      for (Eigen::Index j = 0; j < p.k; ++j)
        if (unit(rng) < density) J(r, j) = u(rng);
    }
    Eigen::VectorXd e(m);
    for (int r = 0; r < m; ++r) e[r] = 0.3 * u(rng);
    p.J.push_back(J);
    p.e.push_back(e);
  }
  p.lo.resize(p.k);
  p.hi.resize(p.k);
  p.base.resize(p.k);
  for (Eigen::Index j = 0; j < p.k; ++j) {
    p.lo[j] = -0.5 - unit(rng);
    p.hi[j] = 0.5 + unit(rng);
    const double where = unit(rng);  // a third of the columns start within 2 cm of a limit
    p.base[j] = where < 0.17 ? p.lo[j] + 0.02 * unit(rng)
                : where < 0.33 ? p.hi[j] - 0.02 * unit(rng)
                               : p.lo[j] + (p.hi[j] - p.lo[j]) * unit(rng);
  }
  if (unit(rng) < 0.5) {  // half the problems pull the last level toward a target pose
    const double mus[] = {1e-4, 1e-2, 1.0};
    p.mu = mus[std::uniform_int_distribution<int>(0, 2)(rng)];
    p.target.resize(p.k);
    for (Eigen::Index j = 0; j < p.k; ++j) p.target[j] = p.lo[j] + (p.hi[j] - p.lo[j]) * unit(rng);
  }
  return p;
}

void load(PrioritizedStep& step, const Problem& p) {
  step.reset(p.k);
  for (std::size_t l = 0; l < p.J.size(); ++l) step.add_level(p.J[l], p.e[l]);
  if (p.mu > 0.0) step.set_prior(p.mu, p.target);
}

TEST(PrioritizedStep, MatchesTheNormalEquationsReferenceOnRandomLevelsWithLimits) {
  std::mt19937 rng(2026);
  PrioritizedStep step;  // one solver reused for every problem, as solve_ik does
  int pinned = 0, multi_level = 0, with_prior = 0;
  const double dampings[] = {1e-6, 1e-3, 0.1, 1.0};
  for (int trial = 0; trial < 300; ++trial) {
    const Problem p = random_problem(rng);
    step.set_exact(trial % 2 == 1);  // both arithmetics (set_exact: per-pinned-set products, LDLT)
    load(step, p);
    // Several solves on the same levels (the Gram matrices are cached between them).
    for (int s = 0; s < 3; ++s) {
      const double lambda2 = dampings[std::uniform_int_distribution<int>(0, 3)(rng)];
      const std::size_t limit = std::uniform_int_distribution<std::size_t>(1, p.J.size())(rng);
      bool limits_met = false;
      const Eigen::VectorXd want = reference_step(p, lambda2, limit, &limits_met);
      const Eigen::VectorXd got = step.solve(lambda2, limit, p.base, p.lo, p.hi);
      ASSERT_EQ(got.size(), p.k);
      const double scale = std::max(1.0, want.cwiseAbs().maxCoeff());
      ASSERT_LT((got - want).cwiseAbs().maxCoeff(), 1e-8 * scale)
          << "trial " << trial << " solve " << s << ": k " << p.k << ", " << p.J.size() << " levels, limit " << limit
          << ", lambda2 " << lambda2;
      if (limits_met) {
        EXPECT_TRUE(((p.base + got - p.lo).array() >= -1e-9).all() && ((p.hi - p.base - got).array() >= -1e-9).all())
            << "trial " << trial;
      }
      const bool at_limit = ((p.base + got - p.lo).array().abs() < 1e-12).any() ||
                            ((p.hi - p.base - got).array().abs() < 1e-12).any();
      pinned += at_limit;
      multi_level += limit > 1;
      with_prior += p.mu > 0.0 && limit == p.J.size();
    }
  }
  // The random sets really exercise pinning and priorities.
  EXPECT_GT(pinned, 200);
  EXPECT_GT(multi_level, 200);
  EXPECT_GT(with_prior, 200);
}

TEST(PrioritizedStep, LowerLevelLeavesAMetHigherLevelAlone) {
  // With little damping (1e-8) and level 0 of full row rank, the step meets level 0's linearisation
  // whatever level 1 asks, and level 1 gets the least-squares best in what is left.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Index k = 12;
  Eigen::MatrixXd J0 = Eigen::MatrixXd::NullaryExpr(4, k, [&] { return u(rng); });
  Eigen::MatrixXd J1 = Eigen::MatrixXd::NullaryExpr(3, k, [&] { return u(rng); });
  J1.row(0) = J0.row(2);  // a direct conflict with level 0
  Eigen::VectorXd e0 = Eigen::VectorXd::NullaryExpr(4, [&] { return 0.1 * u(rng); });
  Eigen::VectorXd e1 = Eigen::VectorXd::NullaryExpr(3, [&] { return 0.1 * u(rng); });
  e1[0] = -e0[2] + 0.5;  // level 1 wants row 2 of level 0 elsewhere
  PrioritizedStep step;
  step.reset(k);
  step.add_level(J0, e0);
  step.add_level(J1, e1);
  const Eigen::VectorXd wide = Eigen::VectorXd::Constant(k, 100.0);
  const Eigen::VectorXd dq = step.solve(1e-8, 2, Eigen::VectorXd::Zero(k), -wide, wide);
  EXPECT_LT((J0 * dq - e0).norm(), 1e-6);  // the conflict asks for 0.5 more
  // Level 1's other two rows are met (the null space of level 0 has 8 dimensions).
  EXPECT_LT((J1.bottomRows(2) * dq - e1.tail(2)).norm(), 1e-6);
}

TEST(PrioritizedStep, PriorDecidesOnlyWhatTheLevelsLeaveFree) {
  // Level 0 fixes column 0, level 1 wants column 1 at 0.1, the prior pulls every column toward
  // (1, 1, 0.5) with weight mu on the last level: column 0 stays level 0's (the pull is projected
  // out of its row space), column 1 is the weighted compromise (0.1 + mu) / (1 + mu), column 2,
  // which no level constrains, goes to the target.
  const double mu = 1e-2, lambda2 = 0.0;
  PrioritizedStep step;
  step.reset(3);
  step.add_level(Eigen::RowVector3d(1, 0, 0), Eigen::VectorXd::Constant(1, 0.2));
  step.add_level(Eigen::RowVector3d(0, 1, 0), Eigen::VectorXd::Constant(1, 0.1));
  step.set_prior(mu, Eigen::Vector3d(1, 1, 0.5));
  const Eigen::VectorXd wide = Eigen::VectorXd::Constant(3, 100.0);
  const Eigen::VectorXd dq = step.solve(lambda2, 2, Eigen::VectorXd::Zero(3), -wide, wide);
  EXPECT_NEAR(dq[0], 0.2, 1e-12);
  EXPECT_NEAR(dq[1], (0.1 + mu) / (1 + mu), 1e-12);
  EXPECT_NEAR(dq[2], 0.5, 1e-12);
  // A solve that stops above the last level has no prior: column 2 does not move.
  EXPECT_EQ(step.solve(lambda2, 1, Eigen::VectorXd::Zero(3), -wide, wide)[2], 0.0);
  EXPECT_THROW(step.set_prior(-1.0, Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(step.set_prior(1.0, Eigen::Vector2d::Zero()), std::invalid_argument);
}

// Inequality rows (session 15): J_i dq >= e_i, kept by the step's active set over the cascade.
// Two columns; level 0 a one-sided plane on column 0 (dq0 >= e0), level 1 pulls both columns.
Eigen::VectorXd plane_step(PrioritizedStep& step, double e0, double pull0, double pull1) {
  step.reset(2);
  step.set_exact(true);
  step.add_level(Eigen::RowVector2d(1, 0), Eigen::VectorXd::Constant(1, e0), std::vector<char>{1});
  Eigen::MatrixXd J1 = Eigen::MatrixXd::Identity(2, 2);
  step.add_level(J1, Eigen::Vector2d(pull0, pull1));
  const Eigen::VectorXd wide = Eigen::VectorXd::Constant(2, 100.0);
  return step.solve(1e-12, 2, Eigen::VectorXd::Zero(2), -wide, wide);
}

TEST(PrioritizedStep, InequalityRowStopsAStepPulledAcrossItOnThePlane) {
  PrioritizedStep step;
  // The plane 0.5 away (e0 = -0.5: satisfied now), the pull 2 across it: the step stops on it,
  // and the other column, which the plane does not constrain, goes all the way.
  Eigen::VectorXd dq = plane_step(step, -0.5, -2.0, 1.0);
  EXPECT_NEAR(dq[0], -0.5, 1e-9);
  EXPECT_NEAR(dq[1], 1.0, 1e-9);
  EXPECT_TRUE(step.last_settled());
  EXPECT_GT(step.last_cascades(), 1);  // it had to add the row
  // Not reached: the row is left out and the pull is met.
  dq = plane_step(step, -0.5, -0.2, 1.0);
  EXPECT_NEAR(dq[0], -0.2, 1e-9);
  EXPECT_TRUE(step.last_settled());
  // Violated now (e0 = 0.1 > 0: it starts active) but the level below pulls further out: it is
  // dropped, not held on the plane.
  dq = plane_step(step, 0.1, 0.5, 0.0);
  EXPECT_NEAR(dq[0], 0.5, 1e-9);
  EXPECT_TRUE(step.last_settled());
  // Violated, the level below pulls back in: held on the plane (out by 0.1).
  dq = plane_step(step, 0.1, -0.3, 0.0);
  EXPECT_NEAR(dq[0], 0.1, 1e-9);
  // Without the flag the same row is an equality: the step lands on the plane whatever the pull.
  step.reset(2);
  step.add_level(Eigen::RowVector2d(1, 0), Eigen::VectorXd::Constant(1, -0.5));
  step.add_level(Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(-0.2, 1.0));
  const Eigen::VectorXd wide = Eigen::VectorXd::Constant(2, 100.0);
  EXPECT_NEAR(step.solve(1e-12, 2, Eigen::VectorXd::Zero(2), -wide, wide)[0], -0.5, 1e-9);
  EXPECT_EQ(step.last_cascades(), 1);
}

TEST(PrioritizedStep, InequalityStepIsContinuousWhereTheRowTurnsActive) {
  // Pulled exactly to the plane +- 1e-9, and the plane moved by 1e-9: the step moves by no more
  // than the shift (an active set chosen by a threshold would jump here only if the answers of
  // the two sets differed).
  PrioritizedStep step;
  const Eigen::VectorXd at = plane_step(step, -0.5, -0.5, 0.3);
  for (double shift : {-1e-9, 1e-9}) {
    EXPECT_LE((plane_step(step, -0.5, -0.5 + shift, 0.3) - at).norm(), 2e-9) << shift;
    EXPECT_LE((plane_step(step, -0.5 + shift, -0.5, 0.3) - at).norm(), 2e-9) << shift;
  }
  // A random cascade: 3 planes over 6 columns in level 1 under a level 0 that holds two columns'
  // sum; 4 goals in level 2 pull across them. Every plane is kept (to 1e-9), and a
  // 1e-9 change of every goal moves the step by at most a few times that.
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::VectorXd wide = Eigen::VectorXd::Constant(6, 100.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::MatrixXd P(3, 6);
    for (Eigen::Index i = 0; i < P.size(); ++i) P.data()[i] = g(rng);
    Eigen::VectorXd pe(3);
    for (Eigen::Index i = 0; i < 3; ++i) pe[i] = -0.2 * std::abs(g(rng));
    Eigen::MatrixXd G(4, 6);
    for (Eigen::Index i = 0; i < G.size(); ++i) G.data()[i] = g(rng);
    Eigen::VectorXd ge(4);
    for (Eigen::Index i = 0; i < 4; ++i) ge[i] = g(rng);
    auto solve = [&](const Eigen::VectorXd& goals) -> Eigen::VectorXd {
      step.reset(6);
      step.set_exact(true);
      Eigen::MatrixXd J0 = Eigen::MatrixXd::Zero(1, 6);
      J0(0, 0) = J0(0, 1) = 1.0;
      step.add_level(J0, Eigen::VectorXd::Zero(1));
      step.add_level(P, pe, std::vector<char>(3, 1));
      step.add_level(G, goals);
      return step.solve(1e-8, 3, Eigen::VectorXd::Zero(6), -wide, wide);
    };
    const Eigen::VectorXd dq = solve(ge);
    ASSERT_TRUE(step.last_settled()) << trial;
    EXPECT_NEAR(dq[0] + dq[1], 0.0, 1e-7) << trial;
    EXPECT_GE((P * dq - pe).minCoeff(), -1e-7) << trial;
    Eigen::VectorXd moved = ge;
    for (Eigen::Index i = 0; i < 4; ++i) moved[i] += 1e-9 * g(rng);
    EXPECT_LE((solve(moved) - dq).norm(), 1e-6) << trial;
  }
}

TEST(PrioritizedStep, RejectsMismatchedSizes) {
  PrioritizedStep step;
  step.reset(5);
  EXPECT_THROW(step.add_level(Eigen::MatrixXd::Zero(2, 4), Eigen::VectorXd::Zero(2)), std::invalid_argument);
  EXPECT_THROW(step.add_level(Eigen::MatrixXd::Zero(2, 5), Eigen::VectorXd::Zero(3)), std::invalid_argument);
  step.add_level(Eigen::MatrixXd::Identity(2, 5), Eigen::VectorXd::Ones(2));
  const Eigen::VectorXd ok = Eigen::VectorXd::Ones(5);
  EXPECT_THROW(step.solve(1e-6, 1, Eigen::VectorXd::Zero(4), -ok, ok), std::invalid_argument);
  EXPECT_THROW(step.add_level(Eigen::MatrixXd::Identity(2, 5), Eigen::VectorXd::Ones(2), std::vector<char>{1}),
               std::invalid_argument);
}

}  // namespace
}  // namespace posture
