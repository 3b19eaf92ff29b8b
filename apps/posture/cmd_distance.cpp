// posture distance: signed distances and witness points between every pair of named things in a
// scene (obstacles, the floor) and, with a figure, its segments (segment–obstacle, segment–floor,
// and segment–segment for pairs that may not touch).
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "posture/distance.hpp"
#include "posture/error.hpp"
#include "posture/figure.hpp"
#include "posture/kinematics.hpp"
#include "posture/proximity.hpp"
#include "posture/scene.hpp"

namespace {

struct DistanceArgs {
  std::string scene, figure, pose, method = "analytic";
  double spacing = 0.02;
  bool json = false;
  bool no_mesh_depth = false;
};

struct Row {
  std::string a, b;
  double distance;
  Eigen::Vector3d pa, pb;
};

std::string vec(const Eigen::Vector3d& v, bool json) {
  std::ostringstream s;
  s << std::setprecision(json ? 9 : 4) << std::fixed;
  s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

std::function<int()> setup_distance(CLI::App& sub) {
  auto args = std::make_shared<DistanceArgs>();
  sub.add_option("--scene", args->scene, "Scene file (JSON) or shipped name, e.g. scenes/chair_low_beam.json")->required();
  sub.add_option("--figure", args->figure, "Figure file: adds segment-obstacle and segment-segment pairs");
  sub.add_option("--pose", args->pose, "Pose file for the figure (default: its standing pose)");
  sub.add_option("--method", args->method, "analytic (exact shapes) or sensor (points on the segments)")
      ->check(CLI::IsMember({"analytic", "sensor"}));
  sub.add_option("--sensor-spacing", args->spacing, "Sensor spacing in metres (method sensor)")->check(CLI::PositiveNumber);
  sub.add_flag("--json", args->json, "Print one JSON array of {a, b, distance, witness_a, witness_b}");
  sub.add_flag("--no-mesh-depth", args->no_mesh_depth,
               "Shapes crossing a mesh report 0 (the surfaces touch) instead of minus the depth of their deepest "
               "point inside a closed mesh");
  return [args] {
    using namespace posture;
    const Scene scene = load_scene(cli::data_path(args->scene));
    if (!args->pose.empty() && args->figure.empty())
      throw InputError("", "--pose", "a pose needs a figure; add --figure FILE");
    std::vector<Row> rows;
    DistanceRequest request;
    request.mesh_depth = !args->no_mesh_depth;
    const auto& obs = scene.obstacles;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      for (std::size_t j = i + 1; j < obs.size(); ++j) {
        const DistanceResult r = distance(obs[i].shape, obs[j].shape, request);
        rows.push_back({obs[i].name, obs[j].name, r.distance, r.point_a, r.point_b});
      }
      if (scene.floor_height) {
        const DistanceResult r = floor_distance(obs[i].shape, *scene.floor_height);
        rows.push_back({obs[i].name, "floor", r.distance, r.point_a, r.point_b});
      }
    }
    if (!args->figure.empty()) {
      const Figure figure = load_figure(cli::data_path(args->figure));
      Eigen::VectorXd q = args->pose.empty() ? figure.neutral() : load_pose(figure, cli::data_path(args->pose));
      if (scene.figure_root) {  // stand where the scene says: ground position and heading
        q[0] += scene.figure_root->translation().x();
        q[1] += scene.figure_root->translation().y();
        q[3] += rpy_from_rotation(scene.figure_root->linear()).z();
      }
      KinematicsData data(figure);
      forward_kinematics(figure, data, q);
      const WorldShapes ws = world_shapes(figure, data);
      std::vector<std::string> names;
      for (std::size_t k = 0; k < ws.shapes.size(); ++k) {
        const Segment& seg = figure.segments[std::size_t(ws.segment[k])];
        const std::string& sn = seg.shape_names.size() > std::size_t(ws.shape_in_segment[k])
                                    ? seg.shape_names[std::size_t(ws.shape_in_segment[k])] : std::string();
        names.push_back(seg.shapes.size() > 1 ? seg.name + "/" + (sn.empty() ? std::to_string(ws.shape_in_segment[k]) : sn)
                                              : seg.name);
      }
      std::vector<std::pair<int, int>> excluded;
      for (int a = 0; a < figure.segment_count(); ++a)
        for (int b = a + 1; b < figure.segment_count(); ++b)
          if (figure.contact_allowed(a, b)) excluded.emplace_back(a, b);
      ProximityOptions opt;
      opt.horizon = 1e6;  // every pair
      opt.mesh_depth = request.mesh_depth;
      auto model = make_proximity_model(args->method, args->spacing, ws.shapes, ws.segment, excluded, opt);
      const ProximityReport& rep = model->evaluate(ws.shapes, &scene);
      for (const auto& t : rep.terms) {
        const std::string other = t.kind == ProximityTerm::Kind::Floor ? "floor"
                                  : t.kind == ProximityTerm::Kind::Part ? names[std::size_t(t.other)]
                                                                        : obs[std::size_t(t.other)].name;
        rows.push_back({names[std::size_t(t.shape)], other, t.distance, t.point, t.other_point});
      }
    }
    if (args->json) {
      std::cout << "[";
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        std::ostringstream d;
        d << std::setprecision(12) << r.distance;
        std::cout << (i ? ",\n " : "\n ") << "{\"a\": \"" << r.a << "\", \"b\": \"" << r.b << "\", \"distance\": " << d.str()
                  << ", \"witness_a\": " << vec(r.pa, true) << ", \"witness_b\": " << vec(r.pb, true) << "}";
      }
      std::cout << "\n]\n";
    } else {
      std::size_t wa = 1, wb = 1;
      for (const auto& r : rows) {
        wa = std::max(wa, r.a.size());
        wb = std::max(wb, r.b.size());
      }
      std::cout << std::left << std::setw(int(wa)) << "a" << "  " << std::setw(int(wb)) << "b" << "  "
                << std::right << std::setw(10) << "distance" << "  witness_a  witness_b  (m, world)\n";
      for (const auto& r : rows)
        std::cout << std::left << std::setw(int(wa)) << r.a << "  " << std::setw(int(wb)) << r.b << "  " << std::right
                  << std::setw(10) << std::fixed << std::setprecision(4) << r.distance << "  " << vec(r.pa, false)
                  << "  " << vec(r.pb, false) << "\n";
    }
    return static_cast<int>(posture::cli::kOk);
  };
}

posture::cli::CommandRegistrar reg{
    "distance",
    "Signed distances and witness points between every pair of obstacles in a scene, and with a figure, "
    "segment-obstacle and segment-segment (negative = penetration depth).\n"
    "Example: posture distance --scene scenes/chair_low_beam.json --figure figures/human.json --json",
    setup_distance};

}  // namespace
