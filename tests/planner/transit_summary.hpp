#pragma once
// Reading `posture transit`'s printed avoidance summary in tests.
#include <cctype>
#include <string>

namespace posture::test {

/// The number printed right before `what` in the summary ("17 frames with a goal held back" -> 17),
/// or right after `what` when it ends with "(" ("motion goals escaped (" -> the reached count);
/// -1 if absent.
inline long summary_count(const std::string& out, const std::string& what) {
  const std::size_t at = out.find(what.back() == '(' ? what : " " + what);
  if (at == std::string::npos) return -1;
  if (what.back() == '(') {
    std::size_t b = at + what.size(), e = b;
    while (e < out.size() && std::isdigit(static_cast<unsigned char>(out[e]))) ++e;
    return e == b ? -1 : std::stol(out.substr(b, e - b));
  }
  std::size_t b = at;
  while (b > 0 && std::isdigit(static_cast<unsigned char>(out[b - 1]))) --b;
  return b == at ? -1 : std::stol(out.substr(b, at - b));
}

}  // namespace posture::test
