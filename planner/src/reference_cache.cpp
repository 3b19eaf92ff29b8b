#include "posture/reference_cache.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "posture/atomic_file.hpp"
#include "posture/kinematics.hpp"
#include "posture/posture_graph.hpp"

namespace posture {

namespace {

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void fnv1a(std::uint64_t& h, const std::string& text) {
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  h ^= 0xff;  // separator between fields
  h *= 1099511628211ULL;
}

std::string hex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string cache_key(const Figure& figure, const PostureGoal& goal, const Seat& seat, bool on_seat) {
  std::uint64_t h = 14695981039346656037ULL;
  fnv1a(h, "posture-reference-pose 1");
  // The figure: its file's text, or (built in code) its DOF names and limits.
  if (!figure.source.empty()) {
    fnv1a(h, file_text(figure.source));
  } else {
    std::ostringstream s;
    s.precision(17);
    for (int d = 0; d < figure.dof_count(); ++d)
      s << figure.dof_names()[static_cast<std::size_t>(d)] << ' ' << figure.q_min()[d] << ' ' << figure.q_max()[d] << ';';
    fnv1a(h, figure.name + s.str());
  }
  fnv1a(h, goal.file.empty() ? goal.name : file_text(goal.file));
  if (on_seat) {
    std::ostringstream s;
    s.precision(17);
    s << seat.top.x() << ' ' << seat.top.y() << ' ' << seat.top.z() << ' ' << seat.yaw;
    fnv1a(h, s.str());
  }
  return hex(h);
}

}  // namespace

std::string reference_cache_path(const std::string& dir, const Figure& figure, const PostureGoal& goal,
                                 const Seat& seat, bool on_seat) {
  return (std::filesystem::path(dir) /
          (snake_posture_name(goal.name) + "-" + cache_key(figure, goal, seat, on_seat) + ".json"))
      .string();
}

std::optional<Eigen::VectorXd> load_cached_reference(const std::string& path, const Figure& figure,
                                                     const BodyMap& body, const PostureGoal& goal, const Seat& seat,
                                                     double yaw) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != "posture-reference-pose") return std::nullopt;
  const auto dofs = j.find("dofs");
  const auto values = j.find("q");
  if (dofs == j.end() || values == j.end() || !dofs->is_array() || !values->is_array()) return std::nullopt;
  if (dofs->size() != static_cast<std::size_t>(figure.dof_count()) || values->size() != dofs->size())
    return std::nullopt;
  Eigen::VectorXd q(figure.dof_count());
  for (int d = 0; d < figure.dof_count(); ++d) {
    const auto& name = (*dofs)[static_cast<std::size_t>(d)];
    const auto& v = (*values)[static_cast<std::size_t>(d)];
    if (!name.is_string() || name.get<std::string>() != figure.dof_names()[static_cast<std::size_t>(d)] ||
        !v.is_number())
      return std::nullopt;
    q[d] = v.get<double>();
  }
  if (!(figure.clamp(q) - q).isZero(1e-12)) return std::nullopt;
  KinematicsData data(figure);
  forward_kinematics(figure, data, q);
  if (!check_posture(figure, data, body, goal, seat, yaw).ok()) return std::nullopt;
  return q;
}

void store_cached_reference(const std::string& path, const Figure& figure, const PostureGoal& goal,
                            const Eigen::VectorXd& q) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  nlohmann::json j;
  j["format"] = "posture-reference-pose";
  j["version"] = 1;
  j["posture"] = goal.name;
  j["key"] = p.stem().string();
  j["dofs"] = figure.dof_names();
  j["q"] = std::vector<double>(q.data(), q.data() + q.size());
  write_file_atomically(path, j.dump(1) + "\n");
}

}  // namespace posture
