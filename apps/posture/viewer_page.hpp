#pragma once
// The self-contained viewer page shared by `posture view` and `posture snapshot`: a "posture-view"
// JSON document (per-frame world poses of the figure's segments computed here with
// forward_kinematics, the shapes in their segment frames, sensors, obstacles, floor, per-segment
// clearance and witness lines of the closest segment–obstacle pairs and of the closest self pairs
// (segments that may not touch: not parent and child, not in the figure's allowed contacts), C-space
// cells of a reach)
// embedded in one HTML file together with the bundled three.js viewer. Nothing is fetched when
// the page opens.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "posture/figure.hpp"
#include "posture/scene.hpp"
#include "posture/trajectory.hpp"

namespace posture::cli {

struct ViewOptions {
  std::string title;
  double sensor_spacing = 0.06;  // m, spacing of the sensor points shown (0: none)
  int witness_pairs = 3;         // closest segment–obstacle pairs and self pairs drawn per frame
  double self_margin = 0.05;     // m: self pairs (segments not allowed to touch) closer than this are listed
};

/// "figures/human.json", "human" or a path -> an existing file (or the name as given, so the loader
/// reports it). `kind` is the data subdirectory ("figures", "scenes").
std::string resolve_named_file(const std::string& name, const std::string& kind);

/// The figure a trajectory names (or `override_path` if not empty). Throws InputError naming the
/// trajectory's "figure" field when it names none and no override is given.
Figure figure_for(const Trajectory& trajectory, const std::string& trajectory_file, const std::string& override_path);
/// A motion and its figure, read from any trajectory format: .json with the figure it names (or
/// `figure_override`), .bvh and .csv with `figure_override` or, if that is empty, the shipped human
/// (figures/human.json). InputError on a bad file, naming it.
struct Motion {
  Trajectory trajectory;
  Figure figure;
};
Motion read_motion(const std::string& path, const std::string& figure_override);
/// The figure for a BVH or CSV file: `figure_override`, or the shipped human.
inline const char* kDefaultFigure = "human";

/// The scene: `override_path` if not empty, else the trajectory's "scene" (none if that is empty).
std::optional<Scene> scene_for(const Trajectory& trajectory, const std::string& override_path);

/// The posture-view document (format described in docs/viewer.md).
nlohmann::json view_document(const Trajectory& trajectory, const Figure& figure, const Scene* scene,
                             const ViewOptions& options);

/// The bundled viewer script (dist/viewer.js of the build, or $POSTURE_VIEWER_JS). Throws
/// InputError with how to build it if it is missing.
std::string viewer_bundle();

/// A complete HTML page embedding `document` and the viewer bundle.
std::string viewer_html(const nlohmann::json& document);

/// Path of the Chromium executable ($POSTURE_CHROMIUM, the one found at configure time, or
/// "chromium" on PATH). Empty if none is found.
std::string chromium_path();

}  // namespace posture::cli
