// Trajectory files: the lossless "posture-trajectory" JSON, CSV, and dispatch by extension.
// BVH text is built in bvh_export.cpp.
#include "posture/trajectory_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "posture/atomic_file.hpp"
#include "posture/bvh_import.hpp"
#include "posture/csv_import.hpp"
#include "posture/error.hpp"
#include "posture/json_input.hpp"

namespace posture {

namespace {

constexpr const char* kFormatName = "posture-trajectory";
constexpr int kFormatVersion = 1;

nlohmann::json vector_json(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

void check_figure_matches(const Trajectory& tr, const Figure& figure, const std::string& path) {
  const auto& names = figure.dof_names();
  if (tr.dof_names != names) {
    std::string why = "the trajectory has " + std::to_string(tr.dof_names.size()) + " DOFs, figure '" +
                      figure.name + "' has " + std::to_string(names.size());
    if (tr.dof_names.size() == names.size()) {
      for (std::size_t i = 0; i < names.size(); ++i)
        if (tr.dof_names[i] != names[i]) {
          why = "DOF " + std::to_string(i) + " is '" + tr.dof_names[i] + "' in the trajectory but '" + names[i] +
                "' in figure '" + figure.name + "'";
          break;
        }
    }
    throw InputError(path, "dofs", why + "; give the figure the trajectory was made for (--figure)");
  }
  for (std::size_t f = 0; f < tr.frames.size(); ++f)
    if (tr.frames[f].q.size() != static_cast<Eigen::Index>(names.size()))
      throw InputError(path, "frames[" + std::to_string(f) + "].q",
                       "has " + std::to_string(tr.frames[f].q.size()) + " values, expected " +
                           std::to_string(names.size()));
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string number17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// One key per line and one frame per line: readable, diffable, and still plain JSON.
std::string trajectory_json_text(const Trajectory& tr) {
  const nlohmann::json j = trajectory_to_json(tr);
  std::string out = "{\n";
  bool first = true;
  for (const char* key : {"format", "version", "figure", "scene", "fps", "goal_reached", "note", "dofs", "frames",
                          "extra"}) {
    if (!first) out += ",\n";
    first = false;
    out += " \"" + std::string(key) + "\": ";
    if (std::string(key) == "frames") {
      out += "[\n";
      const auto& frames = j.at(key);
      for (std::size_t i = 0; i < frames.size(); ++i) out += "  " + frames[i].dump() + (i + 1 < frames.size() ? ",\n" : "\n");
      out += " ]";
    } else {
      out += j.at(key).dump();
    }
  }
  return out + "\n}\n";
}

}  // namespace

TrajectoryFormat trajectory_format_from_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".json") return TrajectoryFormat::Json;
  if (ext == ".bvh") return TrajectoryFormat::Bvh;
  if (ext == ".csv") return TrajectoryFormat::Csv;
  throw InputError(path, "", "unknown trajectory format '" + ext + "'; name the file .json, .bvh or .csv");
}

nlohmann::json trajectory_to_json(const Trajectory& tr) {
  nlohmann::json j;
  j["format"] = kFormatName;
  j["version"] = kFormatVersion;
  j["figure"] = tr.figure;
  j["scene"] = tr.scene;
  j["fps"] = tr.fps;
  j["goal_reached"] = tr.goal_reached;
  j["note"] = tr.note;
  j["dofs"] = tr.dof_names;
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& f : tr.frames) {
    nlohmann::json o;
    o["t"] = f.t;
    o["q"] = vector_json(f.q);
    o["arc"] = f.arc;
    o["motions"] = f.motions;
    o["contacts"] = f.contacts;
    o["balanced"] = f.balanced;
    o["com"] = {f.com.x(), f.com.y(), f.com.z()};
    o["clearance"] = std::isfinite(f.clearance) ? nlohmann::json(f.clearance) : nlohmann::json(nullptr);
    o["potential"] = f.potential;
    o["iterations"] = f.iterations;
    o["escape"] = f.escape;
    o["closest_pair"] = f.closest_pair;
    frames.push_back(std::move(o));
  }
  j["frames"] = std::move(frames);
  j["extra"] = tr.extra.is_null() ? nlohmann::json::object() : tr.extra;
  return j;
}

Trajectory trajectory_from_json(const nlohmann::json& doc, const std::string& file) {
  JsonField root(doc, file);
  if (!root.is_object()) root.fail("a trajectory file is a JSON object with \"format\": \"posture-trajectory\"");
  const std::string format = root["format"].string();
  if (format != kFormatName)
    root["format"].fail("is '" + format + "', expected '" + std::string(kFormatName) +
                        "' (is this a trajectory written by posture?)");
  const int version = root["version"].integer();
  if (version != kFormatVersion)
    root["version"].fail("is " + std::to_string(version) + "; this posture reads version " +
                         std::to_string(kFormatVersion) + " (convert the file with the posture that wrote it)");

  Trajectory tr;
  tr.figure = root.string_or("figure", "");
  tr.scene = root.string_or("scene", "");
  tr.fps = root.has("fps") ? root["fps"].positive() : 30.0;
  tr.goal_reached = root.boolean_or("goal_reached", true);
  tr.note = root.string_or("note", "");
  tr.dof_names = root["dofs"].strings();
  {
    std::set<std::string> seen;
    for (std::size_t i = 0; i < tr.dof_names.size(); ++i) {
      if (tr.dof_names[i].empty()) root["dofs"][i].fail("is empty; every DOF needs its figure's name");
      if (!seen.insert(tr.dof_names[i]).second)
        root["dofs"][i].fail("'" + tr.dof_names[i] + "' appears twice; DOF names are unique");
    }
  }
  const JsonField frames = root["frames"];
  if (!frames.is_array()) frames.fail("must be an array of frames");
  if (frames.size() == 0) frames.fail("is empty; a trajectory has at least one frame");
  const auto n = static_cast<Eigen::Index>(tr.dof_names.size());
  tr.frames.reserve(frames.size());
  double previous_t = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const JsonField f = frames[i];
    if (!f.is_object()) f.fail("must be an object with at least \"t\" and \"q\"");
    TrajectoryFrame fr;
    fr.t = f["t"].non_negative();
    if (fr.t < previous_t)
      f["t"].fail("is " + number17(fr.t) + ", before the previous frame's " + number17(previous_t) +
                  "; frames are in time order");
    previous_t = fr.t;
    fr.q = f["q"].vector();
    if (fr.q.size() != n)
      f["q"].fail("has " + std::to_string(fr.q.size()) + " values; \"dofs\" names " + std::to_string(n));
    fr.arc = f.string_or("arc", "");
    if (f.has("motions")) fr.motions = f["motions"].strings();
    if (f.has("contacts")) fr.contacts = f["contacts"].strings();
    fr.balanced = f.boolean_or("balanced", true);
    fr.com = f.vec3_or("com", Eigen::Vector3d::Zero());
    if (f.has("clearance") && !f["clearance"].is_null()) fr.clearance = f["clearance"].number();
    fr.potential = f.number_or("potential", 0.0);
    if (f.has("iterations")) fr.iterations = f["iterations"].integer();
    if (fr.iterations < 0) f["iterations"].fail("is negative; it counts avoidance iterations");
    fr.escape = f.string_or("escape", "");
    if (!fr.escape.empty() && fr.escape != "random_walk" && fr.escape != "search")
      f["escape"].fail("is '" + fr.escape + "'; use \"\", \"random_walk\" or \"search\"");
    fr.closest_pair = f.string_or("closest_pair", "");
    tr.frames.push_back(std::move(fr));
  }
  if (root.has("extra")) {
    if (!root["extra"].is_object()) root["extra"].fail("must be an object");
    tr.extra = root["extra"].value();
  }
  return tr;
}

Trajectory read_trajectory(const std::string& path) {
  if (trajectory_format_from_path(path) != TrajectoryFormat::Json)
    throw InputError(path, "", "BVH and CSV trajectories are read with their figure (e.g. posture convert IN OUT --figure human)");
  return trajectory_from_json(read_json_file(path), path);
}

Trajectory read_trajectory(const std::string& path, const Figure& figure) {
  switch (trajectory_format_from_path(path)) {
    case TrajectoryFormat::Json:
      return read_trajectory(path);
    case TrajectoryFormat::Bvh:
      return read_bvh_trajectory(path, figure);
    case TrajectoryFormat::Csv:
      return read_csv_trajectory(path, figure);
  }
  return read_trajectory(path);
}

std::string trajectory_csv(const Trajectory& tr, const Figure& figure) {
  check_figure_matches(tr, figure, tr.figure);
  std::string out = "t,arc";
  for (const auto& name : tr.dof_names) {
    out += ',';
    out += csv_field(name);
  }
  out += "\n";
  for (const auto& f : tr.frames) {
    out += number17(f.t);
    out += ',';
    out += csv_field(f.arc);
    for (Eigen::Index i = 0; i < f.q.size(); ++i) {
      out += ',';
      out += number17(f.q[i]);
    }
    out += "\n";
  }
  return out;
}

void write_trajectory(const Trajectory& tr, const Figure& figure, const std::string& path) {
  switch (trajectory_format_from_path(path)) {
    case TrajectoryFormat::Json:
      write_file_atomically(path, trajectory_json_text(tr));
      return;
    case TrajectoryFormat::Bvh:
      check_figure_matches(tr, figure, path);
      write_file_atomically(path, trajectory_bvh(tr, figure));
      return;
    case TrajectoryFormat::Csv:
      check_figure_matches(tr, figure, path);
      write_file_atomically(path, trajectory_csv(tr, figure));
      return;
  }
}

}  // namespace posture
