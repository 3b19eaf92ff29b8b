// BVH import: a BVH of the figure (as trajectory_bvh writes it) back to the figure's DOFs. See
// bvh_import.hpp.
#include "posture/bvh_import.hpp"

#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "posture/error.hpp"
#include "posture/trajectory_io.hpp"

namespace posture {

namespace {

struct Token {
  std::string text;
  int line = 0;
};

struct Node {
  std::string name;
  int parent = -1;  // index into nodes
  int line = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  bool has_offset = false;
  std::vector<std::string> channels;
  int first_channel = 0;
  bool end_site = false;
};

class Parser {
 public:
  Parser(const std::string& text, std::string file) : file_(std::move(file)) {
    std::istringstream in(text);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      std::istringstream words(line);
      std::string w;
      while (words >> w) tokens_.push_back({w, n});
      if (!tokens_.empty() && tokens_.back().text == "MOTION") break;
    }
    motion_line_ = n;
    std::string rest((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    motion_text_ = std::move(rest);
  }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(file_, "line " + std::to_string(line), what);
  }
  bool done() const { return at_ >= tokens_.size(); }
  const Token& next(const char* expected) {
    if (done()) fail(tokens_.empty() ? 1 : tokens_.back().line, std::string("the file ends where ") + expected + " was expected");
    return tokens_[at_++];
  }
  const Token& peek() const { return tokens_.at(at_); }
  void expect(const std::string& word) {
    const Token& t = next(word.c_str());
    if (t.text != word) fail(t.line, "expected '" + word + "', found '" + t.text + "'");
  }
  double number(const char* what) {
    const Token& t = next(what);
    double v = 0;
    const auto r = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
    if (r.ec != std::errc() || r.ptr != t.text.data() + t.text.size() || !std::isfinite(v))
      fail(t.line, std::string("'") + t.text + "' is not a number (" + what + ")");
    return v;
  }
  int integer(const char* what) {
    const Token& t = next(what);
    int v = 0;
    const auto r = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
    if (r.ec != std::errc() || r.ptr != t.text.data() + t.text.size() || v < 0)
      fail(t.line, std::string("'") + t.text + "' is not a count (" + what + ")");
    return v;
  }

  // HIERARCHY: ROOT/JOINT name { OFFSET x y z CHANNELS n ... children / End Site { OFFSET } }
  void hierarchy() {
    expect("HIERARCHY");
    if (done() || peek().text != "ROOT") fail(done() ? 1 : peek().line, "expected 'ROOT' after HIERARCHY");
    while (!done() && peek().text != "MOTION") {
      const Token& t = next("ROOT");
      if (t.text != "ROOT") fail(t.line, "expected 'ROOT' or 'MOTION', found '" + t.text + "'");
      joint(-1, t.line);
    }
    if (done()) fail(tokens_.empty() ? 1 : tokens_.back().line, "no MOTION section");
    next("MOTION");
  }

  void joint(int parent, int line) {
    Node n;
    n.name = next("a joint name").text;
    n.parent = parent;
    n.line = line;
    const int me = static_cast<int>(nodes.size());
    nodes.push_back(n);
    expect("{");
    while (true) {
      const Token& t = next("'}'");
      if (t.text == "}") break;
      if (t.text == "OFFSET") {
        for (int k = 0; k < 3; ++k) nodes[me].offset[k] = number("OFFSET");
        nodes[me].has_offset = true;
      } else if (t.text == "CHANNELS") {
        const int count = integer("CHANNELS count");
        nodes[me].first_channel = channels;
        for (int k = 0; k < count; ++k) {
          const Token& c = next("a channel name");
          static const char* known[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
          if (std::find_if(std::begin(known), std::end(known), [&](const char* s) { return c.text == s; }) ==
              std::end(known))
            fail(c.line, "joint '" + nodes[me].name + "': '" + c.text + "' is not a channel (CHANNELS " +
                             std::to_string(count) + " promises " + std::to_string(count) + " channel names)");
          nodes[me].channels.push_back(c.text);
        }
        channels += count;
      } else if (t.text == "JOINT") {
        joint(me, t.line);
      } else if (t.text == "End") {
        expect("Site");
        Node e;
        e.name = "End Site";
        e.parent = me;
        e.line = t.line;
        e.end_site = true;
        expect("{");
        expect("OFFSET");
        for (int k = 0; k < 3; ++k) e.offset[k] = number("End Site OFFSET");
        e.has_offset = true;
        expect("}");
        nodes.push_back(e);
      } else {
        fail(t.line, "joint '" + nodes[me].name + "': unexpected '" + t.text + "' (expected OFFSET, CHANNELS, JOINT, End Site or '}')");
      }
    }
    if (!nodes[me].has_offset) fail(line, "joint '" + nodes[me].name + "' has no OFFSET");
  }

  // MOTION: "Frames: N", "Frame Time: T", N rows of `channels` numbers.
  void motion() {
    std::istringstream in(motion_text_);
    std::string line;
    int n = motion_line_;
    auto next_line = [&]() -> bool {
      while (std::getline(in, line)) {
        ++n;
        if (line.find_first_not_of(" \t\r") != std::string::npos) return true;
      }
      return false;
    };
    auto header = [&](const std::string& key) -> std::string {
      if (!next_line()) fail(n, "the file ends where '" + key + "' was expected");
      const auto at = line.find(key);
      if (at == std::string::npos) fail(n, "expected '" + key + " ...', found '" + line + "'");
      std::string v = line.substr(at + key.size());
      v.erase(0, v.find_first_not_of(" \t"));
      v.erase(v.find_last_not_of(" \t\r") + 1);
      return v;
    };
    const std::string frames_text = header("Frames:");
    int frames = 0;
    auto r = std::from_chars(frames_text.data(), frames_text.data() + frames_text.size(), frames);
    if (r.ec != std::errc() || r.ptr != frames_text.data() + frames_text.size() || frames < 1)
      fail(n, "Frames: '" + frames_text + "' is not a frame count >= 1");
    const std::string time_text = header("Frame Time:");
    r = std::from_chars(time_text.data(), time_text.data() + time_text.size(), frame_time);
    if (r.ec != std::errc() || r.ptr != time_text.data() + time_text.size() || !(frame_time > 0))
      fail(n, "Frame Time: '" + time_text + "' is not a positive number of seconds");
    for (int f = 0; f < frames; ++f) {
      if (!next_line())
        fail(n, "the file has " + std::to_string(f) + " MOTION rows; 'Frames:' says " + std::to_string(frames));
      std::vector<double> row;
      row.reserve(channels);
      const char* p = line.data();
      const char* end = line.data() + line.size();
      while (true) {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
        if (p >= end) break;
        double v = 0;
        const auto rr = std::from_chars(p, end, v);
        if (rr.ec != std::errc() || !std::isfinite(v))
          fail(n, "frame " + std::to_string(f) + ": value " + std::to_string(row.size() + 1) + " is not a number");
        row.push_back(v);
        p = rr.ptr;
      }
      if (static_cast<int>(row.size()) != channels)
        fail(n, "frame " + std::to_string(f) + " has " + std::to_string(row.size()) + " values; the HIERARCHY declares " +
                    std::to_string(channels) + " channels");
      rows.push_back(std::move(row));
      row_lines.push_back(n);
    }
  }

  std::vector<Node> nodes;
  int channels = 0;
  double frame_time = 0;
  std::vector<std::vector<double>> rows;
  std::vector<int> row_lines;

 private:
  std::string file_;
  std::vector<Token> tokens_;
  std::size_t at_ = 0;
  int motion_line_ = 0;
  std::string motion_text_;
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

// The representative of `angle` (mod 2 pi) inside [lo, hi] nearest `previous`; if none is inside,
// the one nearest `previous`.
double pick(double angle, double previous, double lo, double hi) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  const double near = angle + two_pi * std::round((previous - angle) / two_pi);
  double best = near;
  bool inside = false;
  for (int k = -2; k <= 2; ++k) {
    const double c = near + k * two_pi;
    if (c < lo - 1e-9 || c > hi + 1e-9) continue;
    if (!inside || std::abs(c - previous) < std::abs(best - previous)) best = c;
    inside = true;
  }
  return best;
}

// Angle of the rotation about unit axis a that takes u to v (both projected onto the plane
// perpendicular to a).
double angle_about(const Eigen::Vector3d& a, Eigen::Vector3d u, Eigen::Vector3d v) {
  u -= a.dot(u) * a;
  v -= a.dot(v) * a;
  return std::atan2(a.dot(u.cross(v)), u.dot(v));
}

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& a) {
  const Eigen::Vector3d t = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return a.cross(t).normalized();
}

// Solves X = prod_i R(axes[i], q_i) for q (closed form for one or two axes, Gauss-Newton from
// `start` otherwise); each angle's representative chosen by pick() (inside [lo, hi], nearest `start`).
Eigen::VectorXd solve_axes(const std::vector<Eigen::Vector3d>& axes, const Eigen::Matrix3d& X,
                           const Eigen::VectorXd& start, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const int n = static_cast<int>(axes.size());
  Eigen::VectorXd q = start;
  if (n == 0) return q;
  if (n == 1) {
    const Eigen::Vector3d w = any_perpendicular(axes[0]);
    q[0] = pick(angle_about(axes[0], w, X * w), start[0], lo[0], hi[0]);
    return q;
  }
  if (n == 2 && std::abs(axes[0].dot(axes[1])) < 1.0 - 1e-9) {
    // X a2 = R(a1, q1) a2 (R(a2, q2) leaves a2 alone), then R(a2, q2) = R(a1, q1)^T X.
    q[0] = pick(angle_about(axes[0], axes[1], X * axes[1]), start[0], lo[0], hi[0]);
    const Eigen::Matrix3d Y = Eigen::AngleAxisd(q[0], axes[0]).toRotationMatrix().transpose() * X;
    const Eigen::Vector3d w = any_perpendicular(axes[1]);
    q[1] = pick(angle_about(axes[1], w, Y * w), start[1], lo[1], hi[1]);
    return q;
  }
  for (int it = 0; it < 100; ++it) {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::MatrixXd J(3, n);
    for (int i = 0; i < n; ++i) {
      J.col(i) = R * axes[i];  // world angular velocity per unit dq_i
      R = R * Eigen::AngleAxisd(q[i], axes[i]).toRotationMatrix();
    }
    const Eigen::AngleAxisd err(X * R.transpose());
    const Eigen::Vector3d e = err.angle() * err.axis();
    if (e.norm() < 1e-14) break;
    q += J.transpose() * (J * J.transpose() + 1e-12 * Eigen::Matrix3d::Identity()).ldlt().solve(e);
  }
  for (int i = 0; i < n; ++i) q[i] = pick(q[i], start[i], lo[i], hi[i]);
  return q;
}

}  // namespace

Trajectory trajectory_from_bvh(const std::string& text, const Figure& figure, const std::string& file) {
  Parser p(text, file);
  p.hierarchy();
  const auto layout = bvh_layout(figure);
  const std::string who = "figure '" + figure.name + "'";

  // Joints <-> segments: same names, same parents, same offsets, same channels.
  std::vector<int> node_of(layout.size(), -1);
  for (std::size_t i = 0; i < p.nodes.size(); ++i) {
    const Node& n = p.nodes[i];
    if (n.end_site) continue;
    const int s = figure.segment_index(n.name);
    if (s < 0)
      p.fail(n.line, "joint '" + n.name + "' is not a segment of " + who +
                         "; this BVH is of another skeleton (convert BVH files that posture wrote, with --figure of that figure)");
    if (node_of[s] >= 0) p.fail(n.line, "joint '" + n.name + "' appears twice");
    node_of[s] = static_cast<int>(i);
    const BvhJoint& b = layout[s];
    const std::string parent = n.parent < 0 ? "" : p.nodes[n.parent].name;
    const std::string want_parent = b.parent < 0 ? "" : layout[b.parent].name;
    if (parent != want_parent)
      p.fail(n.line, "joint '" + n.name + "' has parent '" + (parent.empty() ? "(none: ROOT)" : parent) + "' but in " +
                         who + " its parent is '" + (want_parent.empty() ? "(none: root)" : want_parent) +
                         "'; this BVH is of another skeleton");
    const double off = (n.offset - b.offset).norm();
    if (off > 1e-6 * std::max(1.0, b.offset.norm()))
      p.fail(n.line, "joint '" + n.name + "' OFFSET is " + std::to_string(off) + " m away from " + who +
                         "'s; this BVH is of another skeleton (or another figure file: give it with --figure)");
    if (n.channels != b.channels)
      p.fail(n.line, "joint '" + n.name + "' has CHANNELS " + std::to_string(n.channels.size()) + " (" +
                         join(n.channels) + "); " + who + " gives it CHANNELS " + std::to_string(b.channels.size()) +
                         " (" + join(b.channels) + ") as posture writes it");
  }
  for (std::size_t s = 0; s < layout.size(); ++s)
    if (node_of[s] < 0)
      p.fail(1, "segment '" + layout[s].name + "' of " + who + " has no joint in this BVH; it is of another skeleton");
  p.motion();

  Trajectory tr;
  tr.figure = figure.source;
  tr.dof_names = figure.dof_names();
  double fps = 1.0 / p.frame_time;
  if (std::abs(fps - std::round(fps)) < 1e-6 * fps) fps = std::round(fps);
  tr.fps = fps;
  const Eigen::Matrix3d M = zup_to_yup();
  const double rad = std::numbers::pi / 180.0;
  Eigen::VectorXd previous = figure.neutral();
  for (std::size_t f = 0; f < p.rows.size(); ++f) {
    const auto& row = p.rows[f];
    TrajectoryFrame fr;
    fr.t = static_cast<double>(f) / fps;
    fr.q = previous;
    for (std::size_t s = 0; s < layout.size(); ++s) {
      const BvhJoint& b = layout[s];
      const Segment& seg = figure.segments[s];
      const Node& n = p.nodes[node_of[s]];
      if (!b.euler) {
        for (std::size_t c = 0; c < b.channels.size(); ++c) {
          const double v = row[n.first_channel + c];
          if (b.dof[c] >= 0) {
            fr.q[b.dof[c]] = b.sign[c] * v * rad;
          } else if (b.channels[c].ends_with("rotation") && std::abs(v) > 1e-9) {
            p.fail(p.row_lines[f], "frame " + std::to_string(f) + ": joint '" + b.name + "' " + b.channels[c] + " is " +
                                       std::to_string(v) + " degrees but " + who +
                                       " cannot turn it about that axis (keep that channel 0)");
          }
        }
      } else {
        // Channels: (position x y z for the root), then Z X Y Euler angles of the local rotation.
        const std::size_t e0 = b.channels.size() - 3;
        const Eigen::Matrix3d L =
            (Eigen::AngleAxisd(row[n.first_channel + e0] * rad, Eigen::Vector3d::UnitZ()) *
             Eigen::AngleAxisd(row[n.first_channel + e0 + 1] * rad, Eigen::Vector3d::UnitX()) *
             Eigen::AngleAxisd(row[n.first_channel + e0 + 2] * rad, Eigen::Vector3d::UnitY()))
                .toRotationMatrix();
        const Eigen::Matrix3d parent_to_bvh =
            seg.parent < 0 ? M : Eigen::Matrix3d(layout[seg.parent].frame.transpose());
        // L = P R_origin prod R(a_i, q_i) F  =>  prod R(a_i, q_i) = R_origin^T P^T L F^T.
        const Eigen::Matrix3d X = seg.origin.rotation().transpose() * parent_to_bvh.transpose() * L * b.frame.transpose();
        std::vector<Eigen::Vector3d> axes;
        std::vector<int> ids;
        for (int i = 0; i < seg.dof_count(); ++i)
          if (seg.joint.dofs[i].type == Dof::Type::Revolute) {
            axes.push_back(seg.joint.dofs[i].axis.normalized());
            ids.push_back(seg.first_dof + i);
          }
        Eigen::VectorXd start(ids.size()), lo(ids.size()), hi(ids.size());
        for (std::size_t k = 0; k < ids.size(); ++k) {
          start[k] = previous[ids[k]];
          lo[k] = figure.q_min()[ids[k]];
          hi[k] = figure.q_max()[ids[k]];
        }
        const Eigen::VectorXd q = solve_axes(axes, X, start, lo, hi);
        for (std::size_t k = 0; k < ids.size(); ++k) fr.q[ids[k]] = q[k];
        const double off = (bvh_local_rotation(figure, layout, static_cast<int>(s), fr.q) - L).norm();
        if (off > 1e-6)
          p.fail(p.row_lines[f], "frame " + std::to_string(f) + ": joint '" + b.name +
                                     "' has a rotation its DOFs cannot make (off by " + std::to_string(off) +
                                     "); was it edited in another program?");
      }
      if (seg.parent < 0) {
        // Root position channels: the segment origin in the BVH world. Solve for the sliding DOFs.
        const Eigen::Vector3d world = M.transpose() * Eigen::Vector3d(row[n.first_channel], row[n.first_channel + 1],
                                                                      row[n.first_channel + 2]);
        std::vector<int> ids;
        std::vector<Eigen::Vector3d> cols;
        Eigen::Matrix3d R = seg.origin.rotation();
        for (int i = 0; i < seg.dof_count(); ++i) {
          const Dof& d = seg.joint.dofs[i];
          const double v = fr.q[seg.first_dof + i];
          if (d.type == Dof::Type::Prismatic) {
            ids.push_back(seg.first_dof + i);
            cols.push_back(R * d.axis);
          } else {
            R = R * Eigen::AngleAxisd(v, d.axis.normalized()).toRotationMatrix();
          }
        }
        const Eigen::Vector3d want = world - seg.origin.translation();
        if (!ids.empty()) {
          Eigen::MatrixXd A(3, ids.size());
          for (std::size_t k = 0; k < ids.size(); ++k) A.col(k) = cols[k];
          const Eigen::VectorXd x = A.colPivHouseholderQr().solve(want);
          for (std::size_t k = 0; k < ids.size(); ++k) fr.q[ids[k]] = x[k];
          if ((A * x - want).norm() > 1e-6)
            p.fail(p.row_lines[f], "frame " + std::to_string(f) + ": root position cannot be reached by " + who +
                                       "'s root DOFs");
        } else if (want.norm() > 1e-6) {
          p.fail(p.row_lines[f], "frame " + std::to_string(f) + ": the root moves but " + who + "'s root cannot slide");
        }
      }
    }
    previous = fr.q;
    tr.frames.push_back(std::move(fr));
  }
  return tr;
}

Trajectory read_bvh_trajectory(const std::string& path, const Figure& figure) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot be read (does the file exist?)");
  std::stringstream ss;
  ss << in.rdbuf();
  return trajectory_from_bvh(ss.str(), figure, path);
}

}  // namespace posture
