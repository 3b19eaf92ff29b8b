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
  std::size_t level_count() const { return used_; }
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
    Eigen::MatrixXd gram;  // J J^T (levels solved with no basis above them, not exact)
    bool gram_valid = false;
    struct Gram {
      std::vector<char> pinned;  // the pinned columns it was formed for
      Eigen::MatrixXd product;   // Jt Jt^T of the level's rows with those columns pinned
    };
    std::vector<Gram> grams;     // formed since add_level (any damping, any level limit)
    std::size_t next_gram = 0;   // the entry replaced next when the cache is full
  };
  void solve_spd();
  const Eigen::MatrixXd& gram_for(Level& level, const Eigen::MatrixXd& Jt);

  Eigen::Index k_ = 0;
  std::vector<Level> levels_;
  std::size_t used_ = 0;
  double mu_ = 0.0;
  bool exact_ = false;
  Eigen::VectorXd prior_;
  // Work buffers, reused between solves.
  Eigen::VectorXd dq_, fixed_, rhs_, y_, back_, pull_;
  std::vector<char> locked_;
  std::vector<Eigen::Index> locked_list_;
  Eigen::MatrixXd Jm_, Jt_, A_, Zbuf_, Jp_, pinned_gram_;
  Eigen::Index zc_ = 0;
  Eigen::LLT<Eigen::MatrixXd> llt_;  // A is positive definite (lambda2 > 0 added to a Gram matrix)
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;  // for lambda2 = 0
};

}  // namespace posture
