// Prioritised damped least squares in row space, with pinned limits (see prioritized_step.hpp).
#include "posture/prioritized_step.hpp"

#include <algorithm>
#include <stdexcept>

namespace posture {

void PrioritizedStep::reset(Eigen::Index columns) {
  k_ = columns;
  used_ = 0;
  mu_ = 0.0;
}

void PrioritizedStep::set_prior(double mu, const Eigen::Ref<const Eigen::VectorXd>& target) {
  if (!(mu >= 0.0) || (mu > 0.0 && target.size() != k_))
    throw std::invalid_argument("PrioritizedStep::set_prior: mu must be >= 0 and the target have one value per column");
  mu_ = mu;
  if (mu > 0.0) prior_ = target;
}

void PrioritizedStep::add_level(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& e) {
  if (J.cols() != k_ || J.rows() != e.size())
    throw std::invalid_argument("PrioritizedStep::add_level: rows or columns do not match");
  if (used_ == levels_.size()) levels_.emplace_back();
  Level& level = levels_[used_++];
  level.J = J;
  level.e = e;
  level.inequality.clear();
  level.gram_valid = false;
  level.grams.clear();
  level.next_gram = 0;
}

void PrioritizedStep::add_level(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& e,
                                const std::vector<char>& inequality) {
  if (static_cast<Eigen::Index>(inequality.size()) != J.rows())
    throw std::invalid_argument("PrioritizedStep::add_level: the inequality flags need one entry per row");
  add_level(J, e);
  if (std::any_of(inequality.begin(), inequality.end(), [](char c) { return c != 0; }))
    levels_[used_ - 1].inequality = inequality;
}

// y_ = A_^-1 rhs_ (Cholesky; pivoted LDLT if A_ is only semi-definite, with no damping).
void PrioritizedStep::solve_spd() {
  llt_.compute(A_);
  if (llt_.info() == Eigen::Success) {
    y_ = llt_.solve(rhs_);
  } else {
    ldlt_.compute(A_);
    y_ = ldlt_.solve(rhs_);
  }
}

void extend_orthonormal_basis(Eigen::MatrixXd& Z, Eigen::Index& count, const Eigen::MatrixXd& J) {
  for (Eigen::Index r = 0; r < J.rows(); ++r) {
    Eigen::VectorXd v = J.row(r).transpose();
    const double n0 = v.norm();
    if (n0 < 1e-12) continue;
    for (int pass = 0; pass < 2; ++pass) v -= Z.leftCols(count) * (Z.leftCols(count).transpose() * v);
    const double nv = v.norm();
    if (nv < 1e-8 * n0 || nv < 1e-12) continue;
    Z.col(count++) = v / nv;
  }
}

// The product J J^T of a level's (pinned-masked, projected) rows Jt for the current pinned set,
// from the cache of this set of levels or formed and stored (at most kGramCache sets per level).
const Eigen::MatrixXd& PrioritizedStep::gram_for(Level& level, const Eigen::MatrixXd& Jt) {
  constexpr std::size_t kGramCache = 8;
  for (const Level::Gram& g : level.grams)
    if (g.pinned == locked_) return g.product;
  if (level.grams.size() < kGramCache) level.grams.emplace_back();
  Level::Gram& g = level.grams[level.next_gram];
  level.next_gram = (level.next_gram + 1) % kGramCache;
  g.pinned = locked_;
  g.product.noalias() = Jt * Jt.transpose();
  return g.product;
}

const Eigen::VectorXd& PrioritizedStep::solve(double lambda2, std::size_t level_limit, const Eigen::VectorXd& base,
                                              const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  if (base.size() != k_ || lo.size() != k_ || hi.size() != k_)
    throw std::invalid_argument("PrioritizedStep::solve: base or limits have the wrong size");
  cascades_ = 1;
  settled_ = true;
  const std::size_t levels = std::min(level_limit, used_);
  for (std::size_t l = 0; l < levels; ++l)
    if (!levels_[l].inequality.empty()) return solve_active_set(lambda2, level_limit, base, lo, hi);
  return solve_cascade(lambda2, level_limit, base, lo, hi);
}

// The inequality rows' active set (see the header). Each candidate set's cascade is solved by
// inner_ over the levels' active rows (every level added, so the prior and the level limit mean
// the same there); the rows' checks use the full rows of this object.
const Eigen::VectorXd& PrioritizedStep::solve_active_set(double lambda2, std::size_t level_limit,
                                                         const Eigen::VectorXd& base, const Eigen::VectorXd& lo,
                                                         const Eigen::VectorXd& hi) {
  const std::size_t levels = std::min(level_limit, used_);
  if (!inner_) inner_ = std::make_unique<PrioritizedStep>();
  active_.resize(used_);
  for (std::size_t l = 0; l < used_; ++l) {
    const Level& level = levels_[l];
    active_[l].assign(static_cast<std::size_t>(level.J.rows()), 1);
    if (level.inequality.empty()) continue;
    for (Eigen::Index i = 0; i < level.J.rows(); ++i)
      if (level.inequality[static_cast<std::size_t>(i)]) active_[l][static_cast<std::size_t>(i)] = level.e[i] > 0.0;
  }
  auto cascade = [&]() -> const Eigen::VectorXd& {
    inner_->reset(k_);
    inner_->set_exact(exact_);
    for (std::size_t l = 0; l < used_; ++l) {
      const Level& level = levels_[l];
      const std::vector<char>& a = active_[l];
      const Eigen::Index rows = static_cast<Eigen::Index>(std::count(a.begin(), a.end(), char(1)));
      if (rows == level.J.rows()) {
        inner_->add_level(level.J, level.e);
        continue;
      }
      Jsub_.resize(rows, k_);
      esub_.resize(rows);
      Eigen::Index r = 0;
      for (Eigen::Index i = 0; i < level.J.rows(); ++i)
        if (a[static_cast<std::size_t>(i)]) {
          Jsub_.row(r) = level.J.row(i);
          esub_[r++] = level.e[i];
        }
      inner_->add_level(Jsub_, esub_);
    }
    if (mu_ > 0.0) inner_->set_prior(mu_, prior_);
    return inner_->solve(lambda2, level_limit, base, lo, hi);
  };
  // How far the step x leaves inequality row i of level l short (> 0: violated).
  auto shortfall = [&](const Eigen::VectorXd& x, std::size_t l, Eigen::Index i) {
    return levels_[l].e[i] - levels_[l].J.row(i).dot(x);
  };
  constexpr double kViolation = 1e-10;  // in the rows' (weighted) units
  best_ = cascade();
  int solves = 1;
  settled_ = false;
  while (solves < kActiveSetSolves) {
    // The most violated inactive row (first in level and row order among equals).
    double worst = kViolation;
    std::size_t wl = 0;
    Eigen::Index wi = -1;
    for (std::size_t l = 0; l < levels; ++l) {
      if (levels_[l].inequality.empty()) continue;
      for (Eigen::Index i = 0; i < levels_[l].J.rows(); ++i) {
        if (!levels_[l].inequality[static_cast<std::size_t>(i)] || active_[l][static_cast<std::size_t>(i)]) continue;
        const double v = shortfall(best_, l, i);
        if (v > worst) {
          worst = v;
          wl = l;
          wi = i;
        }
      }
    }
    if (wi >= 0) {
      active_[wl][static_cast<std::size_t>(wi)] = 1;
      best_ = cascade();
      ++solves;
      continue;
    }
    // None violated: drop the first active inequality row the step keeps without it.
    bool dropped = false;
    for (std::size_t l = 0; l < levels && !dropped && solves < kActiveSetSolves; ++l) {
      if (levels_[l].inequality.empty()) continue;
      for (Eigen::Index i = 0; i < levels_[l].J.rows() && solves < kActiveSetSolves; ++i) {
        char& a = active_[l][static_cast<std::size_t>(i)];
        if (!levels_[l].inequality[static_cast<std::size_t>(i)] || !a) continue;
        a = 0;
        trial_ = cascade();
        ++solves;
        if (shortfall(trial_, l, i) <= kViolation) {
          best_.swap(trial_);
          dropped = true;
          break;
        }
        a = 1;
      }
    }
    if (!dropped) {
      settled_ = solves < kActiveSetSolves;
      break;
    }
  }
  cascades_ = solves;
  dq_ = best_;
  return dq_;
}

const Eigen::VectorXd& PrioritizedStep::solve_cascade(double lambda2, std::size_t level_limit,
                                                      const Eigen::VectorXd& base, const Eigen::VectorXd& lo,
                                                      const Eigen::VectorXd& hi) {
  const Eigen::Index k = k_;
  const std::size_t levels = std::min(level_limit, used_);
  locked_.assign(static_cast<std::size_t>(k), 0);
  locked_list_.clear();
  fixed_.setZero(k);  // steps of pinned columns (to their limit)
  Eigen::Index total_rows = 0;
  for (std::size_t l = 0; l < used_; ++l) total_rows += levels_[l].J.rows();
  if (Zbuf_.rows() != k || Zbuf_.cols() < total_rows) Zbuf_.resize(k, std::max<Eigen::Index>(total_rows, 1));

  std::size_t pinned_in_gram = 0;  // locked_list_ entries already subtracted from pinned_gram_
  std::size_t pinned_level = used_;  // the level whose Gram matrix pinned_gram_ holds
  for (int round = 0; round < 6; ++round) {
    dq_ = fixed_;
    zc_ = 0;
    const bool any_locked = !locked_list_.empty();
    for (std::size_t l = 0; l < levels; ++l) {
      Level& level = levels_[l];
      const Eigen::Index m = level.J.rows();
      // The prior's pull c (see the header), in the null space of the levels above, 0 on pinned columns.
      const bool prior = mu_ > 0.0 && l + 1 == used_;
      const double s = prior ? lambda2 + mu_ : lambda2;
      if (prior) {
        pull_ = (mu_ / s) * (prior_ - base - dq_);
        for (Eigen::Index j : locked_list_) pull_[j] = 0.0;
        if (zc_ > 0) pull_.noalias() -= Zbuf_.leftCols(zc_) * (Zbuf_.leftCols(zc_).transpose() * pull_);
        dq_ += pull_;  // the rows below (if any) then correct what the pull does to this level
      }
      if (m == 0) continue;
      const bool more = l + 1 < used_ && l + 1 < level_limit;
      rhs_ = level.e - level.J * dq_;
      if (any_locked && (zc_ > 0 || more || exact_)) {
        Jm_ = level.J;
        for (Eigen::Index j : locked_list_) Jm_.col(j).setZero();
      }
      const Eigen::MatrixXd& J = any_locked && (zc_ > 0 || more || exact_) ? Jm_ : level.J;
      if (zc_ == 0 && !exact_) {
        // Nothing above: A = J J^T over the unpinned columns, from the Gram matrix of the level
        // minus the pinned columns (subtracted once per solve, as they are pinned).
        // Only the lower triangles are formed (J J^T is symmetric; the Cholesky and LDLT of
        // solve_spd read nothing else): half the multiply-adds of the full product.
        if (!level.gram_valid) {
          level.gram.setZero(m, m);
          level.gram.selfadjointView<Eigen::Lower>().rankUpdate(level.J);
          level.gram_valid = true;
        }
        const Eigen::MatrixXd& gram = level.gram;
        if (locked_list_.empty()) {
          A_ = gram;
        } else {
          if (pinned_level != l) {
            pinned_gram_ = gram;
            pinned_in_gram = 0;
            pinned_level = l;
          }
          const Eigen::Index fresh = static_cast<Eigen::Index>(locked_list_.size() - pinned_in_gram);
          if (fresh > 0) {
            Jp_.resize(m, fresh);
            for (Eigen::Index c = 0; c < fresh; ++c) Jp_.col(c) = level.J.col(locked_list_[pinned_in_gram + c]);
            pinned_gram_.selfadjointView<Eigen::Lower>().rankUpdate(Jp_, -1.0);
            pinned_in_gram = locked_list_.size();
          }
          A_ = pinned_gram_;
        }
        A_.diagonal().array() += s;
        solve_spd();
        back_.noalias() = level.J.transpose() * y_;
        for (Eigen::Index j : locked_list_) back_[j] = 0.0;
        dq_ += back_;
      } else {
        // Jt: the rows projected on the null space of the levels above; A = Jt Jt^T formed (or
        // taken from the cache for this pinned set) and factorised by LDLT when exact.
        if (zc_ > 0)
          Jt_.noalias() = J - (J * Zbuf_.leftCols(zc_)) * Zbuf_.leftCols(zc_).transpose();
        else
          Jt_ = J;
        A_ = gram_for(level, Jt_);
        A_.diagonal().array() += s;
        if (exact_) {
          ldlt_.compute(A_);
          dq_.noalias() += Jt_.transpose() * ldlt_.solve(rhs_);
        } else {
          solve_spd();
          dq_.noalias() += Jt_.transpose() * y_;
        }
      }
      if (more) extend_orthonormal_basis(Zbuf_, zc_, J);
    }
    // Pin columns whose step would cross a limit, and re-solve without them.
    bool changed = false;
    for (Eigen::Index j = 0; j < k; ++j) {
      if (locked_[static_cast<std::size_t>(j)]) continue;
      const double to = base[j] + dq_[j];
      if (to > hi[j] + 1e-12) {
        fixed_[j] = hi[j] - base[j];
      } else if (to < lo[j] - 1e-12) {
        fixed_[j] = lo[j] - base[j];
      } else {
        continue;
      }
      locked_[static_cast<std::size_t>(j)] = 1;
      locked_list_.push_back(j);
      changed = true;
    }
    if (!changed) break;
  }
  return dq_;
}

}  // namespace posture
