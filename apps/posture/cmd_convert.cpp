// posture convert: a trajectory from one format to another, both chosen by the file extensions
// (.json, .bvh, .csv).
#include <iostream>

#include "command.hpp"
#include "posture/trajectory_io.hpp"
#include "viewer_page.hpp"

namespace {

struct ConvertArgs {
  std::string in, out, figure;
};

std::function<int()> setup_convert(CLI::App& sub) {
  auto args = std::make_shared<ConvertArgs>();
  sub.add_option("input", args->in, "Trajectory to read: .json (posture-trajectory), .bvh or .csv")->required();
  sub.add_option("output", args->out, "File to write: .json, .bvh or .csv")->required();
  sub.add_option("--figure", args->figure,
                 "Figure file or shipped name (default: the one a .json names; for .bvh and .csv input: human)");
  return [args] {
    using namespace posture;
    // Bad extensions fail before anything is read.
    const TrajectoryFormat from = trajectory_format_from_path(args->in);
    const TrajectoryFormat to = trajectory_format_from_path(args->out);
    std::size_t frames = 0;
    if (from == TrajectoryFormat::Json && to == TrajectoryFormat::Json && args->figure.empty()) {
      const Trajectory tr = read_trajectory(args->in);
      write_trajectory(tr, Figure{}, args->out);  // JSON to JSON needs no figure
      frames = tr.frames.size();
    } else {
      const cli::Motion m = cli::read_motion(args->in, args->figure);
      write_trajectory(m.trajectory, m.figure, args->out);
      frames = m.trajectory.frames.size();
    }
    if (!cli::global_options().quiet) std::cout << args->out << " (" << frames << " frames)\n";
    return static_cast<int>(cli::kOk);
  };
}

posture::cli::CommandRegistrar reg{
    "convert",
    "Convert a trajectory between JSON, BVH and CSV, chosen by the files' extensions (BVH and CSV input need\n"
    "the figure: --figure, default human).\n"
    "Example: posture transit --from Stand --to Squat --out squat.json && posture convert squat.json squat.bvh && "
    "posture convert squat.bvh squat_back.json",
    setup_convert};

}  // namespace
