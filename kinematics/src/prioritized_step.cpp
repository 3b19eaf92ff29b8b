// Prioritised damped least squares in row space, with pinned limits (see prioritized_step.hpp).
#include "posture/prioritized_step.hpp"

#include <algorithm>
#include <stdexcept>

namespace posture {
namespace {
// An inequality row's state in the active set: 0 left out, 1 held, 2 left out after a drop, 3 held
// again after one (a row is dropped at most once per round: the search cannot cycle).
bool held(char state) { return state == 1 || state == 3; }
}  // namespace

void PrioritizedStep::reset(Eigen::Index columns) {
  k_ = columns;
  used_ = 0;
  mu_ = 0.0;
  active_valid_ = false;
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
  active_valid_ = false;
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

// w.y = w.A^-1 w.rhs (Cholesky; pivoted LDLT if A is only semi-definite, with no damping).
void PrioritizedStep::solve_spd(Level::Work& w) {
  w.llt.compute(w.A);
  if (w.llt.info() == Eigen::Success) {
    w.y = w.llt.solve(w.rhs);
  } else {
    w.ldlt.compute(w.A);
    w.y = w.ldlt.solve(w.rhs);
  }
}

void extend_orthonormal_basis(Eigen::MatrixXd& Z, Eigen::Index& count, const Eigen::MatrixXd& J) {
  // Workspaces kept between calls (no heap traffic once sized). Each pass is exactly what
  // `v -= Z_c * (Z_c^T v)` evaluates (both products into temporaries, then the subtraction), so
  // the result is the same to the bit (session 16).
  thread_local Eigen::VectorXd v, c, p;
  if (c.size() < Z.cols()) c.resize(Z.cols());  // c.head(count): no reallocation as count grows
  for (Eigen::Index r = 0; r < J.rows(); ++r) {
    v = J.row(r).transpose();
    const double n0 = v.norm();
    if (n0 < 1e-12) continue;
    for (int pass = 0; pass < 2; ++pass) {
      c.head(count).noalias() = Z.leftCols(count).transpose() * v;
      p.noalias() = Z.leftCols(count) * c.head(count);
      v -= p;
    }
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
  return solve_cascade(lambda2, level_limit, base, lo, hi);
}

// The prior's pull c (see the header) on level l if it is the regularised last one: added to dq_,
// in the null space of the levels above, 0 on pinned columns (the rows of the level then correct
// what it does to them). Returns the level's damping s (lambda2, plus mu with the prior).
double PrioritizedStep::prior_pull(std::size_t l, double lambda2, const Eigen::VectorXd& base) {
  if (!(mu_ > 0.0 && l + 1 == used_)) return lambda2;
  const double s = lambda2 + mu_;
  pull_ = (mu_ / s) * (prior_ - base - dq_);
  for (Eigen::Index j : locked_list_) pull_[j] = 0.0;
  if (zc_ > 0) {
    if (zt_.size() < zc_) zt_.resize(Zbuf_.cols());
    zt_.head(zc_).noalias() = Zbuf_.leftCols(zc_).transpose() * pull_;  // the inner product's temporary, kept
    pull_.noalias() -= Zbuf_.leftCols(zc_) * zt_.head(zc_);
  }
  dq_ += pull_;
  return s;
}

// Level l of a cascade below the first level with inequality rows: its active rows only (all of a
// level without inequality rows), A = Jt Jt^T formed each time (the active set changes it and the
// basis above), pinned columns masked.
void PrioritizedStep::solve_general_level(std::size_t l, double lambda2, std::size_t level_limit,
                                          const Eigen::VectorXd& base) {
  Level& level = levels_[l];
  Level::Work& w = level.work;
  const Eigen::MatrixXd* J = &level.J;
  const Eigen::VectorXd* e = &level.e;
  if (!level.inequality.empty()) {
    const std::vector<char>& a = active_[l];
    const Eigen::Index rows = static_cast<Eigen::Index>(std::count_if(a.begin(), a.end(), held));
    w.Jsub.resize(rows, k_);
    w.esub.resize(rows);
    Eigen::Index r = 0;
    for (Eigen::Index i = 0; i < level.J.rows(); ++i)
      if (held(a[static_cast<std::size_t>(i)])) {
        w.Jsub.row(r) = level.J.row(i);
        w.esub[r++] = level.e[i];
      }
    J = &w.Jsub;
    e = &w.esub;
  }
  const double s = prior_pull(l, lambda2, base);
  if (J->rows() == 0) return;
  const bool more = l + 1 < used_ && l + 1 < level_limit;
  w.rhs.noalias() = *e - *J * dq_;
  w.Jm = *J;
  for (Eigen::Index j : locked_list_) w.Jm.col(j).setZero();
  if (zc_ > 0) {
    w.JZ.noalias() = w.Jm * Zbuf_.leftCols(zc_);  // the inner product's temporary, kept
    w.Jt.noalias() = w.Jm - w.JZ * Zbuf_.leftCols(zc_).transpose();
  }
  else
    w.Jt = w.Jm;
  w.A.noalias() = w.Jt * w.Jt.transpose();
  w.A.diagonal().array() += s;
  if (exact_) {
    w.ldlt.compute(w.A);
    w.y = w.ldlt.solve(w.rhs);
  } else {
    solve_spd(w);
  }
  dq_.noalias() += w.Jt.transpose() * w.y;
  if (more) extend_orthonormal_basis(Zbuf_, zc_, w.Jm);
}

constexpr double kMetResidual = 1e-8;  // in the rows' (weighted) units

// How much the levels below l gain (> 0) when active inequality row i of level l is let off its
// plane (see solve_active_set), for the step best_: along its row projected off every other held
// row of levels top..l and the levels above (pinned columns masked), the first level below whose
// residual r that changes decides, r.(J d) / (|r| |J d|); 0 when none does.
double PrioritizedStep::release_gain(std::size_t top, std::size_t l, Eigen::Index i, std::size_t levels,
                                     const Eigen::VectorXd& base) {
  Eigen::Index count = zc_top_;
  if (Zd_.rows() != k_ || Zd_.cols() < Zbuf_.cols()) Zd_.resize(k_, Zbuf_.cols());
  Zd_.leftCols(count) = Zbuf_.leftCols(count);
  for (std::size_t m = top; m <= l; ++m) {
    const Level& level = levels_[m];
    const std::vector<char>& a = active_[m];
    const Eigen::Index rows = static_cast<Eigen::Index>(std::count_if(a.begin(), a.end(), held)) - (m == l ? 1 : 0);
    if (rows <= 0) continue;
    Jsub_.resize(rows, k_);
    Eigen::Index r = 0;
    for (Eigen::Index j = 0; j < level.J.rows(); ++j)
      if (held(a[static_cast<std::size_t>(j)]) && !(m == l && j == i)) Jsub_.row(r++) = level.J.row(j);
    for (Eigen::Index j : locked_list_) Jsub_.col(j).setZero();
    extend_orthonormal_basis(Zd_, count, Jsub_);
  }
  pull_ = levels_[l].J.row(i).transpose();
  for (Eigen::Index j : locked_list_) pull_[j] = 0.0;
  if (count > 0) {
    if (zt_.size() < count) zt_.resize(Zd_.cols());
    zt_.head(count).noalias() = Zd_.leftCols(count).transpose() * pull_;
    pull_.noalias() -= Zd_.leftCols(count) * zt_.head(count);
  }
  if (pull_.norm() < 1e-12) return 0.0;
  for (std::size_t p = l + 1; p < levels; ++p) {
    Level& below = levels_[p];
    Eigen::VectorXd& rhs = below.work.rhs;
    Eigen::VectorXd& back = below.work.back;
    rhs.noalias() = below.e - below.J * best_;
    back.noalias() = below.J * pull_;
    double v = rhs.dot(back), scale = rhs.norm() * back.norm();
    if (mu_ > 0.0 && p + 1 == used_) {  // the prior is part of the last level's objective
      gap_ = mu_ * (prior_ - base - best_);
      v += gap_.dot(pull_);
      scale += gap_.norm() * pull_.norm();
    }
    // Only a level the step leaves short by more than rounding decides (a met level's residual
    // of 1e-12 would give its direction any sign).
    if (rhs.norm() > kMetResidual && scale > 0.0 && std::abs(v) > 1e-9 * scale) return v / scale;
  }
  return 0.0;
}

// The inequality rows' active set (see the header) for the levels from `top` (the first with
// inequality rows) down, over dq_ and the basis the levels above left (kept in dq_top_, zc_top_):
// each candidate set re-solves only those levels. Leaves the answer in dq_.
void PrioritizedStep::solve_active_set(std::size_t top, std::size_t levels, double lambda2, std::size_t level_limit,
                                       const Eigen::VectorXd& base) {
  dq_top_ = dq_;
  const Eigen::Index zc_top = zc_;
  zc_top_ = zc_top;
  for (std::vector<char>& a : active_)
    for (char& c : a) c = held(c) ? 1 : 0;
  const int first = cascades_;  // this round's cascades: cascades_ - first
  auto cascade = [&]() {
    dq_ = dq_top_;
    zc_ = zc_top;
    for (std::size_t l = top; l < levels; ++l) solve_general_level(l, lambda2, level_limit, base);
    ++cascades_;
  };
  // How far the step x leaves inequality row i of level l short (> 0: violated).
  auto shortfall = [&](const Eigen::VectorXd& x, std::size_t l, Eigen::Index i) {
    return levels_[l].e[i] - levels_[l].J.row(i).dot(x);
  };
  constexpr double kViolation = 1e-10;  // in the rows' (weighted) units
  cascade();
  best_ = dq_;
  settled_ = false;
  while (cascades_ - first < kActiveSetSolves) {
    // Every violated row left out is added.
    int added = 0;
    for (std::size_t l = top; l < levels; ++l) {
      if (levels_[l].inequality.empty()) continue;
      for (Eigen::Index i = 0; i < levels_[l].J.rows(); ++i) {
        const char a = active_[l][static_cast<std::size_t>(i)];
        if (!levels_[l].inequality[static_cast<std::size_t>(i)] || a == 1 || a == 3) continue;
        const double v = shortfall(best_, l, i);
        if (v > kViolation) {  // every violated row at once (a drop undoes one not needed)
          char& c = active_[l][static_cast<std::size_t>(i)];
          c = c == 2 ? 3 : 1;  // a row dropped before comes back for good (no cycling)
          ++added;
        }
      }
    }
    if (added > 0) {
      cascade();
      best_ = dq_;
      continue;
    }
    // None violated: the KKT test of the active rows. Row i (level l) moved off its plane along
    // d, its row projected off every other active row of the levels down to l (and the levels
    // above), changes no other of those rows; the first level below whose residual d changes
    // decides: if moving off lowers it, row i holds the step back for nothing and is dropped (the
    // one that gains most, relative to its level's residual and d, first).
    bool dropped = false;
    double gain = 0.0;
    std::size_t dl = 0;
    Eigen::Index di = -1;
    for (std::size_t l = top; l < levels; ++l) {
      if (levels_[l].inequality.empty()) continue;
      for (Eigen::Index i = 0; i < levels_[l].J.rows(); ++i) {
        if (!levels_[l].inequality[static_cast<std::size_t>(i)] || active_[l][static_cast<std::size_t>(i)] != 1) continue;
        const double g = release_gain(top, l, i, levels, base);
        if (g > gain) {
          gain = g;
          dl = l;
          di = i;
        }
      }
    }
    if (di >= 0) {
      active_[dl][static_cast<std::size_t>(di)] = 2;  // inactive, dropped once: not dropped again
      cascade();
      best_ = dq_;
      dropped = true;
    }
    if (!dropped) {
      settled_ = true;
      break;
    }
  }
  dq_ = best_;
}

const Eigen::VectorXd& PrioritizedStep::solve_cascade(double lambda2, std::size_t level_limit,
                                                      const Eigen::VectorXd& base, const Eigen::VectorXd& lo,
                                                      const Eigen::VectorXd& hi) {
  const Eigen::Index k = k_;
  const std::size_t levels = std::min(level_limit, used_);
  // The first level with inequality rows (levels: none); from there down the active set decides.
  std::size_t top = levels;
  for (std::size_t l = 0; l < levels && top == levels; ++l)
    if (!levels_[l].inequality.empty()) top = l;
  if (top < levels) {
    cascades_ = 0;
    // Warm: the last solve's active set when the levels are the same (another damping or limit).
    if (!active_valid_) {
      active_.resize(used_);
      for (std::size_t l = 0; l < used_; ++l) {
        const Level& level = levels_[l];
        active_[l].assign(static_cast<std::size_t>(level.J.rows()), 1);
        for (std::size_t i = 0; i < level.inequality.size(); ++i)
          if (level.inequality[i]) active_[l][i] = level.e[static_cast<Eigen::Index>(i)] > 0.0;
      }
      active_valid_ = true;
    }
  }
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
    for (std::size_t l = 0; l < top; ++l) {
      Level& level = levels_[l];
      Level::Work& w = level.work;
      const Eigen::Index m = level.J.rows();
      const double s = prior_pull(l, lambda2, base);
      if (m == 0) continue;
      const bool more = l + 1 < used_ && l + 1 < level_limit;
      w.rhs.noalias() = level.e - level.J * dq_;
      if (any_locked && (zc_ > 0 || more || exact_)) {
        w.Jm = level.J;
        for (Eigen::Index j : locked_list_) w.Jm.col(j).setZero();
      }
      const Eigen::MatrixXd& J = any_locked && (zc_ > 0 || more || exact_) ? w.Jm : level.J;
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
          w.A = gram;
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
          w.A = pinned_gram_;
        }
        w.A.diagonal().array() += s;
        solve_spd(w);
        back_.noalias() = level.J.transpose() * w.y;
        for (Eigen::Index j : locked_list_) back_[j] = 0.0;
        dq_ += back_;
      } else {
        // Jt: the rows projected on the null space of the levels above; A = Jt Jt^T formed (or
        // taken from the cache for this pinned set) and factorised by LDLT when exact.
        if (zc_ > 0) {
          w.JZ.noalias() = J * Zbuf_.leftCols(zc_);
          w.Jt.noalias() = J - w.JZ * Zbuf_.leftCols(zc_).transpose();
        }
        else
          w.Jt = J;
        w.A = gram_for(level, w.Jt);
        w.A.diagonal().array() += s;
        if (exact_) {
          w.ldlt.compute(w.A);
          w.y = w.ldlt.solve(w.rhs);  // the solve's temporary, kept
          dq_.noalias() += w.Jt.transpose() * w.y;
        } else {
          solve_spd(w);
          dq_.noalias() += w.Jt.transpose() * w.y;
        }
      }
      if (more) extend_orthonormal_basis(Zbuf_, zc_, J);
    }
    if (top < levels) solve_active_set(top, levels, lambda2, level_limit, base);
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
