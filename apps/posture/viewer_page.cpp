// Builds the posture-view document and the self-contained HTML page (see viewer_page.hpp).
#include "viewer_page.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "command.hpp"
#include "posture/broad_phase.hpp"
#include "posture/distance.hpp"
#include "posture/error.hpp"
#include "posture/kinematics.hpp"
#include "posture/sensors.hpp"
#include "posture/trajectory_io.hpp"
#include "progress.hpp"

#ifndef POSTURE_VIEWER_JS
#define POSTURE_VIEWER_JS ""
#endif
#ifndef POSTURE_CHROMIUM
#define POSTURE_CHROMIUM ""
#endif

namespace posture::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Rounded to 0.1 mm / 1e-6: keeps pages small without visible loss.
double r6(double v) { return std::round(v * 1e6) / 1e6; }

json pose_json(const Pose& p) {
  const Eigen::Quaterniond q(p.linear());
  const Eigen::Vector3d t = p.translation();
  return json::array({r6(t.x()), r6(t.y()), r6(t.z()), r6(q.x()), r6(q.y()), r6(q.z()), r6(q.w())});
}

// Shape description for the viewer; meshes are stored once in `meshes` and referred to by index.
json shape_json(const ShapeGeometry& g, json& meshes, std::map<const TriangleMesh*, int>& mesh_ids) {
  auto mesh_ref = [&](const std::shared_ptr<const TriangleMesh>& m) {
    auto it = mesh_ids.find(m.get());
    if (it != mesh_ids.end()) return it->second;
    json verts = json::array(), tris = json::array();
    for (const auto& v : m->vertices)
      for (int k = 0; k < 3; ++k) verts.push_back(r6(v[k]));
    for (const auto& t : m->triangles)
      for (int k = 0; k < 3; ++k) tris.push_back(t[k]);
    meshes.push_back({{"vertices", verts}, {"triangles", tris}, {"source", m->source}});
    const int id = static_cast<int>(meshes.size()) - 1;
    mesh_ids[m.get()] = id;
    return id;
  };
  return std::visit(
      [&](const auto& s) -> json {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Sphere>) return {{"type", "sphere"}, {"radius", s.radius}};
        if constexpr (std::is_same_v<T, Cylinder>)
          return {{"type", "cylinder"}, {"radius", s.radius}, {"length", s.length}};
        if constexpr (std::is_same_v<T, EllipticalCylinder>)
          return {{"type", "elliptical_cylinder"}, {"radius_x", s.radius_x}, {"radius_y", s.radius_y}, {"length", s.length}};
        if constexpr (std::is_same_v<T, Capsule>)
          return {{"type", "capsule"}, {"radius", s.radius}, {"length", s.length}};
        if constexpr (std::is_same_v<T, Box>)
          return {{"type", "box"}, {"size", {s.size.x(), s.size.y(), s.size.z()}}};
        if constexpr (std::is_same_v<T, ConvexPolyhedron>) return {{"type", "convex"}, {"mesh", mesh_ref(s.hull)}};
        if constexpr (std::is_same_v<T, Mesh>) return {{"type", "mesh"}, {"mesh", mesh_ref(s.mesh)}};
      },
      g);
}

// Farthest end of a segment's shapes from its origin (segment frame): where a reach's hand is.
Eigen::Vector3d segment_tip(const Segment& s) {
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  for (const Shape& shape : s.shapes) {
    double half = 0.0;
    if (auto* c = std::get_if<Cylinder>(&shape.geometry)) half = c->length / 2;
    if (auto* c = std::get_if<EllipticalCylinder>(&shape.geometry)) half = c->length / 2;
    if (auto* c = std::get_if<Capsule>(&shape.geometry)) half = c->length / 2;
    for (double sgn : {-1.0, 1.0}) {
      const Eigen::Vector3d p = shape.pose * Eigen::Vector3d(0, 0, sgn * half);
      if (p.norm() > best.norm()) best = p;
    }
  }
  return best;
}

// C-space cells of a reach (Trajectory::extra["cells"]) as world points with their promising-index.
// Accepted: an array of cells, or {"dofs": [names], "site"|"segment": name, "cells": [...]}; a cell is
// {"point": [x,y,z]} or {"q": [full q]} or {"values"|"q": [one per listed dof]} (overlaid on the first
// frame's q), with "index", "promising_index" or "promise", and optionally "free" (false: colliding).
// "dofs", "site", "segment" may also sit beside "cells" in extra (as `posture reach` writes them).
json cells_json(const Trajectory& tr, const Figure& figure, KinematicsData& kd) {
  if (!tr.extra.is_object() || !tr.extra.contains("cells")) return nullptr;
  const json& root = tr.extra.at("cells");
  const std::string where = "extra.cells";
  const json* list = &root;
  std::vector<int> dofs;
  int site = -1, segment = -1;
  // The DOFs, site and segment may sit beside "cells" in extra (as `posture reach` writes them) or
  // inside a "cells" object.
  const json& meta = root.is_object() ? root : tr.extra;
  if (root.is_object()) {
    if (!root.contains("cells") || !root.at("cells").is_array())
      throw InputError(tr.figure, where, "an object must have a \"cells\" array");
    list = &root.at("cells");
  } else if (!root.is_array()) {
    throw InputError("", where, "must be an array of cells or an object with \"cells\"");
  }
  if (meta.contains("dofs") && meta.at("dofs").is_array())
    for (const auto& n : meta.at("dofs")) {
      const int d = n.is_string() ? figure.dof_index(n.get<std::string>()) : -1;
      if (d < 0) throw InputError("", where + ".dofs", "names a DOF the figure does not have: " + n.dump());
      dofs.push_back(d);
    }
  if (meta.contains("site") && meta.at("site").is_string()) site = figure.site_index(meta.at("site").get<std::string>());
  if (meta.contains("segment") && meta.at("segment").is_string())
    segment = figure.segment_index(meta.at("segment").get<std::string>());
  if (segment < 0 && site < 0) {
    const int last = dofs.empty() ? figure.dof_count() - 1 : *std::max_element(dofs.begin(), dofs.end());
    segment = figure.dof_segment(last);  // its tip: the wrist for an elbow DOF
  }
  const Eigen::VectorXd base = tr.frames.front().q;
  json points = json::array();
  for (std::size_t i = 0; i < list->size(); ++i) {
    const json& c = (*list)[i];
    const std::string at = where + "[" + std::to_string(i) + "]";
    if (!c.is_object()) throw InputError("", at, "a cell is an object");
    double index = 0.0;
    if (c.contains("index") && c.at("index").is_number()) index = c.at("index").get<double>();
    else if (c.contains("promising_index") && c.at("promising_index").is_number())
      index = c.at("promising_index").get<double>();
    else if (c.contains("promise") && c.at("promise").is_number())
      index = c.at("promise").get<double>();
    const bool free = !c.contains("free") || !c.at("free").is_boolean() || c.at("free").get<bool>();
    Eigen::Vector3d p;
    if (c.contains("point") && c.at("point").is_array() && c.at("point").size() == 3) {
      p = {c.at("point")[0].get<double>(), c.at("point")[1].get<double>(), c.at("point")[2].get<double>()};
    } else {
      Eigen::VectorXd q = base;
      if (c.contains("q") && c.at("q").is_array() && static_cast<int>(c.at("q").size()) == figure.dof_count()) {
        for (int k = 0; k < figure.dof_count(); ++k) q[k] = c.at("q")[k].get<double>();
      } else if (const char* key = c.contains("values") ? "values" : "q";
                 c.contains(key) && c.at(key).is_array() && !dofs.empty() && c.at(key).size() == dofs.size()) {
        for (std::size_t k = 0; k < dofs.size(); ++k) q[dofs[k]] = c.at(key)[k].get<double>();
      } else {
        throw InputError("", at, "needs \"point\" [x,y,z], \"q\" (one value per DOF) or \"values\" (one per extra.cells.dofs)");
      }
      forward_kinematics(figure, kd, q);
      p = site >= 0 ? site_position(figure, kd, site) : world_point(kd, segment, segment_tip(figure.segments[segment]));
    }
    points.push_back({r6(p.x()), r6(p.y()), r6(p.z()), index, free ? 1 : 0});
  }
  return json{{"points", points}};
}

}  // namespace

std::string resolve_named_file(const std::string& name, const std::string& kind) {
  if (name.empty() || fs::exists(name)) return name;
  // The data directory of this kind first (so "squat" as a figure is not ambiguous with poses).
  for (const std::string& candidate : {kind + "/" + name, kind + "/" + name + ".json"}) {
    const fs::path p = fs::path(data_dir()) / candidate;
    if (fs::exists(p)) return p.string();
  }
  return data_path(name);
}

Figure figure_for(const Trajectory& tr, const std::string& trajectory_file, const std::string& override_path) {
  const std::string name = override_path.empty() ? tr.figure : override_path;
  if (name.empty())
    throw InputError(trajectory_file, "figure", "names no figure; give one with --figure (e.g. --figure human)");
  std::string path = resolve_named_file(name, "figures");
  // A figure path relative to the trajectory file's directory.
  if (!fs::exists(path) && fs::path(name).is_relative()) {
    const fs::path beside = fs::path(trajectory_file).parent_path() / name;
    if (fs::exists(beside)) path = beside.string();
  }
  return load_figure(path);
}

Motion read_motion(const std::string& path, const std::string& figure_override) {
  const TrajectoryFormat format = trajectory_format_from_path(path);
  if (format == TrajectoryFormat::Json) {
    Trajectory tr = read_trajectory(path);
    Figure figure = figure_for(tr, path, figure_override);
    return {std::move(tr), std::move(figure)};
  }
  Figure figure = load_figure(resolve_named_file(figure_override.empty() ? kDefaultFigure : figure_override, "figures"));
  Trajectory tr = read_trajectory(path, figure);
  return {std::move(tr), std::move(figure)};
}

std::optional<Scene> scene_for(const Trajectory& tr, const std::string& override_path) {
  const std::string name = override_path.empty() ? tr.scene : override_path;
  if (name.empty()) return std::nullopt;
  return load_scene(resolve_named_file(name, "scenes"));
}

json view_document(const Trajectory& tr, const Figure& figure, const Scene* scene, const ViewOptions& options) {
  if (tr.frames.empty()) throw InputError(tr.figure, "frames", "is empty; nothing to show");
  if (tr.dof_names != figure.dof_names())
    throw InputError(tr.figure, "dofs", "do not match figure '" + figure.name +
                                            "'; give the figure the motion was made for (--figure)");
  json doc;
  doc["format"] = "posture-view";
  doc["version"] = 1;
  doc["title"] = options.title;
  doc["figure"] = figure.name;
  doc["scene"] = scene ? scene->source : "";
  doc["fps"] = tr.fps;
  doc["goal_reached"] = tr.goal_reached;
  doc["note"] = tr.note;

  json meshes = json::array();
  std::map<const TriangleMesh*, int> mesh_ids;
  json segments = json::array();
  json sensors = json::array();
  for (std::size_t j = 0; j < figure.segments.size(); ++j) {
    const Segment& s = figure.segments[j];
    json shapes = json::array();
    for (const Shape& shape : s.shapes) {
      json d = shape_json(shape.geometry, meshes, mesh_ids);
      d["pose"] = pose_json(shape.pose);
      shapes.push_back(std::move(d));
      if (options.sensor_spacing > 0) {
        const SensorSet set = place_sensors(shape.geometry, options.sensor_spacing);
        for (const auto& p : set.points) {
          const Eigen::Vector3d ps = shape.pose * p;
          sensors.push_back({{"name", s.name}, {"segment", j}, {"p", {r6(ps.x()), r6(ps.y()), r6(ps.z())}}});
        }
      }
    }
    segments.push_back({{"name", s.name}, {"shapes", shapes}});
  }
  doc["segments"] = segments;
  doc["sensors"] = sensors;

  json obstacles = json::array();
  if (scene)
    for (const auto& o : scene->obstacles) {
      obstacles.push_back({{"name", o.name}, {"shape", shape_json(o.shape.geometry, meshes, mesh_ids)},
                           {"pose", pose_json(o.shape.pose)}});
    }
  doc["obstacles"] = obstacles;
  doc["floor"] = (scene == nullptr) ? json(0.0) : (scene->floor_height ? json(*scene->floor_height) : json(nullptr));

  KinematicsData kd(figure);
  WorldShapes ws;
  std::vector<Aabb> boxes;
  SweepAndPrune sweep;
  struct SelfPair {
    double d;
    int a, b;
    Eigen::Vector3d pa, pb;
  };
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  json frames = json::array();
  const int nseg = figure.segment_count();
  Progress bar("frames", tr.frames.size());
  for (const auto& f : tr.frames) {
    bar.step();
    forward_kinematics(figure, kd, f.q);
    json fr;
    fr["t"] = f.t;
    fr["arc"] = f.arc;
    fr["motions"] = f.motions;
    fr["clearance"] = std::isfinite(f.clearance) ? json(f.clearance) : json(nullptr);
    fr["closest_pair"] = f.closest_pair;
    fr["escape"] = f.escape;
    fr["balanced"] = f.balanced;
    json poses = json::array();
    for (int j = 0; j < nseg; ++j)
      for (const auto& v : pose_json(kd.world[j])) poses.push_back(v);
    fr["segments"] = std::move(poses);
    const auto [blo, bhi] = figure_bounds(figure, kd);
    lo = lo.cwiseMin(blo);
    hi = hi.cwiseMax(bhi);

    world_shapes(figure, kd, ws);
    {
      // Self pairs: the closest pairs of segments that may not touch (not parent and child, not in
      // the figure's allowed contacts), within options.self_margin of each other.
      boxes.resize(ws.shapes.size());
      for (std::size_t k = 0; k < ws.shapes.size(); ++k) boxes[k] = world_aabb(ws.shapes[k]);
      std::map<std::pair<int, int>, SelfPair> closest;
      for (const auto& [a, b] : sweep.self_pairs(boxes, options.self_margin)) {
        const int sa = ws.segment[a], sb = ws.segment[b];
        if (sa == sb || figure.contact_allowed(sa, sb)) continue;
        const DistanceResult r = distance(ws.shapes[a], ws.shapes[b]);
        if (r.distance > options.self_margin) continue;
        const auto key = std::minmax(sa, sb);
        auto it = closest.find(key);
        if (it == closest.end() || r.distance < it->second.d)
          closest[key] = {r.distance, sa, sb, r.point_a, r.point_b};
      }
      std::vector<SelfPair> pairs;
      for (const auto& [key, pair] : closest) pairs.push_back(pair);
      std::sort(pairs.begin(), pairs.end(), [](const SelfPair& x, const SelfPair& y) { return x.d < y.d; });
      json self = json::array();
      std::vector<double> self_clear(nseg, std::numeric_limits<double>::infinity());
      for (const auto& pair : pairs) {
        self_clear[pair.a] = std::min(self_clear[pair.a], pair.d);
        self_clear[pair.b] = std::min(self_clear[pair.b], pair.d);
      }
      for (int k = 0; k < std::min<int>(options.witness_pairs, static_cast<int>(pairs.size())); ++k) {
        const SelfPair& x = pairs[k];
        self.push_back({r6(x.pa.x()), r6(x.pa.y()), r6(x.pa.z()), r6(x.pb.x()), r6(x.pb.y()), r6(x.pb.z()), r6(x.d),
                        x.a, x.b});
      }
      fr["self_witness"] = self;
      json sc = json::array();
      for (double d : self_clear) sc.push_back(std::isfinite(d) ? json(r6(d)) : json(nullptr));
      fr["segment_self_clearance"] = sc;
    }
    if (scene && !scene->obstacles.empty()) {
      std::vector<double> seg_clear(nseg, std::numeric_limits<double>::infinity());
      struct Pair {
        double d;
        int seg;
        Eigen::Vector3d a, b;
      };
      std::vector<Pair> best(nseg, Pair{std::numeric_limits<double>::infinity(), -1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
      for (std::size_t k = 0; k < ws.shapes.size(); ++k)
        for (const auto& o : scene->obstacles) {
          const DistanceResult r = distance(ws.shapes[k], o.shape);
          const int seg = ws.segment[k];
          if (r.distance < best[seg].d) best[seg] = {r.distance, seg, r.point_a, r.point_b};
          seg_clear[seg] = std::min(seg_clear[seg], r.distance);
        }
      json sc = json::array();
      for (double d : seg_clear) sc.push_back(std::isfinite(d) ? json(r6(d)) : json(nullptr));
      fr["segment_clearance"] = sc;
      std::sort(best.begin(), best.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
      json witness = json::array();
      for (int k = 0; k < std::min<int>(options.witness_pairs, nseg); ++k) {
        if (best[k].seg < 0) break;
        witness.push_back({r6(best[k].a.x()), r6(best[k].a.y()), r6(best[k].a.z()), r6(best[k].b.x()),
                           r6(best[k].b.y()), r6(best[k].b.z()), r6(best[k].d)});
      }
      fr["witness"] = witness;
      if (!std::isfinite(f.clearance)) fr["clearance"] = r6(best[0].d);
    }
    frames.push_back(std::move(fr));
  }
  doc["frames"] = std::move(frames);
  if (scene)
    for (const auto& o : scene->obstacles) {  // keep obstacles near the figure in view
      const Eigen::Vector3d c = o.shape.pose.translation();
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
  doc["bounds"] = {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
  doc["meshes"] = meshes;
  doc["cells"] = cells_json(tr, figure, kd);
  return doc;
}

std::string viewer_bundle() {
  std::string path;
  if (const char* env = std::getenv("POSTURE_VIEWER_JS"); env && *env) path = env;
  else path = POSTURE_VIEWER_JS;
  std::ifstream in(path, std::ios::binary);
  if (path.empty() || !in)
    throw InputError(path.empty() ? "viewer.js" : path, "",
                     "the viewer bundle is not built; install node and npm (scripts/setup --with-viewer), "
                     "re-run cmake and build the target posture_viewer");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string viewer_html(const json& document) {
  std::string data = document.dump();
  // '<' only occurs inside JSON strings: escaping it keeps "</script>" out of the page.
  std::string safe;
  safe.reserve(data.size());
  for (char c : data) {
    if (c == '<') safe += "\\u003c";
    else safe += c;
  }
  std::string script = viewer_bundle();
  for (std::size_t at = 0; (at = script.find("</script", at)) != std::string::npos; at += 2) script.replace(at, 2, "<\\/");
  std::string title = document.value("title", std::string("posture"));
  std::string esc;
  for (char c : title) {
    if (c == '<') esc += "&lt;";
    else if (c == '&') esc += "&amp;";
    else esc += c;
  }
  return "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
         esc + "</title>\n</head>\n<body>\n<script type=\"application/json\" id=\"posture-data\">" + safe +
         "</script>\n<script>\n" + script + "\n</script>\n</body>\n</html>\n";
}

std::string chromium_path() {
  if (const char* env = std::getenv("POSTURE_CHROMIUM"); env && *env) return env;
  const std::string configured = POSTURE_CHROMIUM;
  if (!configured.empty() && configured.find("NOTFOUND") == std::string::npos && fs::exists(configured))
    return configured;
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return "";
}

}  // namespace posture::cli
