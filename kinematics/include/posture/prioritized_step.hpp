#pragma once
// One step of prioritised damped least squares with joint limits: the inner solve of solve_ik.
//
// Levels are added most important first; each has rows J (m_l x k, over k columns) and errors e.
// Level l is solved in the null space of the (limit-masked) rows of the levels above it:
//   Jt = J_l (I - Z Z^T),  dq += Jt^T (Jt Jt^T + lambda^2 I)^-1 (e_l - J_l dq)
// with Z an orthonormal basis of the rows above (Gram-Schmidt). This is the m x m ("row space")
// form of the damped normal equations (Jt^T Jt + lambda^2 I) x = Jt^T r; the push-through identity
// makes both the same step, and m (the level's rows) is much smaller than k on the human figure.
// Columns whose step would cross a limit are pinned at the limit and the step is re-solved without
// them (at most 6 rounds). Each level's product Jt Jt^T is formed once per pinned set and reused by
// every solve of the same levels (any damping, any level limit); for a level with nothing above it
// the pinned columns are subtracted from J J^T instead (unless set_exact).
//
// An optional prior (set_prior) makes the last level a regularised one: it also minimises
// mu |base + dq - target|^2 inside the null space of the levels above, i.e. level l's increment x
// solves min |Jt x - r|^2 + lambda^2 |x|^2 + mu |x - d|^2, d = target - base - dq, x in that null
// space: x = P c + Jt^T (Jt Jt^T + s I)^-1 (r - Jt c), s = lambda^2 + mu, c = (mu / s) d.
//
// Rows may be inequalities (add_level's `inequality`): row i of a level then asks only
// J_i dq >= e_i (a one-sided plane: the point's distance d plus its step stays >= 0 for e = -d).
// The step keeps them by an active set over the cascade (session 15), searched for the levels from
// the first with inequality rows down (the levels above are solved once per round of the limits'
// pinning): the rows violated at the start (e_i > 0) begin held (as equalities in their level, so
// also fixing the levels below in their null space), the rest left out; a solve of the same levels
// again (another damping or level limit) starts from the last one's set. Every left-out row the
// step violates is then held; when none is, a held row is let go when moving off its plane (along
// its row projected off the other held rows above and beside it) lowers the first level below
// that this changes (a KKT multiplier of the wrong sign), the largest such gain first. A row is
// let go at most once per round, so the search ends (at most kActiveSetSolves cascades a round).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace posture {

/// Orthonormalises the rows of J against Z.leftCols(count) (two passes of classical Gram-Schmidt)
/// and appends the new directions to Z, advancing count; rows (nearly) inside the basis add
/// nothing. Z must have room for J.rows() more columns. Shared by solve_ik and PrioritizedStep.
void extend_orthonormal_basis(Eigen::MatrixXd& Z, Eigen::Index& count, const Eigen::MatrixXd& J);

class PrioritizedStep {
 public:
  /// Starts a new set of levels over k columns (keeps the allocated buffers).
  void reset(Eigen::Index columns);
  /// Appends the next (less important) level. J must have `columns` columns.
  void add_level(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& e);
  /// The same, with rows flagged in `inequality` (size J.rows(); nonzero: J_i dq >= e_i) kept as
  /// inequalities (see above). All zero: as add_level(J, e).
  void add_level(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& e,
                 const std::vector<char>& inequality);
  std::size_t level_count() const { return used_; }
  /// Cascades solved by the last solve() (1 without inequality rows; the active-set search's count
  /// with them).
  int last_cascades() const { return cascades_; }
  /// Whether the last solve()'s active-set search ended with no inequality row violated and none
  /// it could drop (true without inequality rows).
  bool last_settled() const { return settled_; }
  static constexpr int kActiveSetSolves = 40;
  /// Exact (default off): every level's A = Jt Jt^T is formed from its pinned-masked rows (cached
  /// per pinned set) and factorised by LDLT, which reproduces the rounding of solve_ik's own step
  /// before it moved onto this class. Off: a level with nothing above it takes J J^T once and
  /// subtracts the pinned columns, and A is factorised by Cholesky (faster; the same step up to
  /// rounding). Kept by reset().
  void set_exact(bool exact) { exact_ = exact; }
  /// Regularises the last level toward `target` (absolute column values, size k) with weight mu
  /// (0: no prior). Used by solves whose level_limit includes the last level; cleared by reset().
  void set_prior(double mu, const Eigen::Ref<const Eigen::VectorXd>& target);

  /// The step for damping lambda2 (= lambda^2) over the first level_limit levels, keeping
  /// lo <= base + dq <= hi per column (base: the current values; lo, hi: the limits).
  /// Returns dq (size k); valid until the next call.
  const Eigen::VectorXd& solve(double lambda2, std::size_t level_limit, const Eigen::VectorXd& base,
                               const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);

 private:
  struct Level {
    Eigen::MatrixXd J;
    Eigen::VectorXd e;
    std::vector<char> inequality;  // per row (empty: all equalities)
    Eigen::MatrixXd gram;  // J J^T (levels solved with no basis above them, not exact)
    bool gram_valid = false;
    struct Gram {
      std::vector<char> pinned;  // the pinned columns it was formed for
      Eigen::MatrixXd product;   // Jt Jt^T of the level's rows with those columns pinned
    };
    std::vector<Gram> grams;     // formed since add_level (any damping, any level limit)
    std::size_t next_gram = 0;   // the entry replaced next when the cache is full
    // The level's solve workspaces (session 16): kept per level, so that their sizes (the level's
    // rows) stay put between solves and nothing is reallocated in the cascade.
    struct Work {
      Eigen::VectorXd rhs, y, back, esub;
      Eigen::MatrixXd Jm, Jt, JZ, A, Jsub;
      Eigen::LLT<Eigen::MatrixXd> llt;    // A is positive definite (lambda2 > 0 added to a Gram matrix)
      Eigen::LDLT<Eigen::MatrixXd> ldlt;  // for lambda2 = 0
    } work;
  };
  void solve_spd(Level::Work& w);
  const Eigen::VectorXd& solve_cascade(double lambda2, std::size_t level_limit, const Eigen::VectorXd& base,
                                       const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);
  double prior_pull(std::size_t l, double lambda2, const Eigen::VectorXd& base);
  void solve_general_level(std::size_t l, double lambda2, std::size_t level_limit, const Eigen::VectorXd& base);
  double release_gain(std::size_t top, std::size_t l, Eigen::Index i, std::size_t levels, const Eigen::VectorXd& base);
  void solve_active_set(std::size_t top, std::size_t levels, double lambda2, std::size_t level_limit,
                        const Eigen::VectorXd& base);
  const Eigen::MatrixXd& gram_for(Level& level, const Eigen::MatrixXd& Jt);

  Eigen::Index k_ = 0;
  std::vector<Level> levels_;
  std::size_t used_ = 0;
  double mu_ = 0.0;
  bool exact_ = false;
  int cascades_ = 0;
  bool settled_ = true;
  Eigen::VectorXd prior_;
  // The inequality rows' active set: active_[l][i] for row i of level l, kept between solves of
  // the same levels (active_valid_) as the next one's start.
  std::vector<std::vector<char>> active_;
  bool active_valid_ = false;
  Eigen::VectorXd best_, dq_top_;
  Eigen::Index zc_top_ = 0;
  Eigen::MatrixXd Zd_;
  Eigen::MatrixXd Jsub_;  // release_gain's rows
  // Work buffers, reused between solves (the levels' own in Level::work).
  Eigen::VectorXd dq_, fixed_, back_, pull_, zt_, gap_;
  std::vector<char> locked_;
  std::vector<Eigen::Index> locked_list_;
  Eigen::MatrixXd Zbuf_, Jp_, pinned_gram_;
  Eigen::Index zc_ = 0;
};

}  // namespace posture
