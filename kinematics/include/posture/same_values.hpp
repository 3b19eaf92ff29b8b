#pragma once
// Whether two Eigen matrices or vectors hold the same values: equal shapes and every entry equal
// (operator==, so 0.0 equals -0.0 and NaN equals nothing). Dynamic sizes may differ, which plain
// Eigen == does not allow.

namespace posture {

template <class A, class B>
bool same_values(const A& a, const B& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

}  // namespace posture
