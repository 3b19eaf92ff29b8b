// posture view: writes one self-contained HTML page that plays a motion in 3-D.
#include <iostream>

#include "command.hpp"
#include "posture/atomic_file.hpp"
#include "posture/trajectory_io.hpp"
#include "viewer_page.hpp"

namespace {

struct ViewArgs {
  std::string motion, scene, figure, out, title;
  double sensor_spacing = 0.06;
};

std::function<int()> setup_view(CLI::App& sub) {
  auto args = std::make_shared<ViewArgs>();
  sub.add_option("motion", args->motion, "Trajectory to show: .json (posture-trajectory), .bvh or .csv (with --figure, default human)")->required();
  sub.add_option("--scene", args->scene, "Scene file or shipped scene name (default: the one the motion names)");
  sub.add_option("--figure", args->figure, "Figure file or shipped name (default: the one the motion names)");
  sub.add_option("-o,--out", args->out, "HTML file to write")->required();
  sub.add_option("--title", args->title, "Caption of the page (default: the motion file's name)");
  sub.add_option("--sensor-spacing", args->sensor_spacing, "Spacing of the sensor points shown, m (0: none)")
      ->check(CLI::NonNegativeNumber);
  return [args] {
    using namespace posture;
    const cli::Motion motion = cli::read_motion(args->motion, args->figure);
    const Trajectory& tr = motion.trajectory;
    const Figure& figure = motion.figure;
    const auto scene = cli::scene_for(tr, args->scene);
    cli::ViewOptions opt;
    opt.title = args->title.empty() ? args->motion : args->title;
    opt.sensor_spacing = args->sensor_spacing;
    const std::string html = cli::viewer_html(cli::view_document(tr, figure, scene ? &*scene : nullptr, opt));
    write_file_atomically(args->out, html);
    if (!cli::global_options().quiet)
      std::cout << "viewer page: " << args->out << " (" << tr.frames.size() << " frames; open it in a browser)\n";
    return static_cast<int>(cli::kOk);
  };
}

posture::cli::CommandRegistrar reg{
    "view",
    "Write a self-contained HTML page (three.js bundled in) that plays a motion in 3-D: play/pause, timeline,\n"
    "sensors, closest pairs, clearance colours, C-space cells of a reach.\n"
    "Example: posture transit --from Stand --to Squat --out squat.json && posture view squat.json --out squat.html",
    setup_view};

}  // namespace
