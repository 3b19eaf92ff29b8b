// `posture demo`: the main job on shipped data, as a script of the other commands run in-process:
// the figure and one posture's forward kinematics, then the paper's examples — sit on a chair
// and stand up under a low beam without and with collision avoidance (Figs. 9–11), and the reach
// under a table (Fig. 8) — written to DIR as trajectories (JSON, BVH) and viewer pages (HTML).
#include <filesystem>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "posture/error.hpp"

namespace {

struct DemoOptions {
  std::string out = "out/demo";
  bool no_viewer = false;
};

// Runs one registered command with a command line, exactly as `posture NAME ARGS` would.
int run_command(const std::string& name, const std::string& args) {
  using namespace posture::cli;
  for (const CommandInfo& info : command_registry()) {
    if (info.name != name) continue;
    CLI::App app{info.description, name};
    std::function<int()> fn = info.setup(app);
    app.parse(args, false);
    if (!global_options().quiet) std::cout << "\n$ posture " << name << " " << args << "\n" << std::flush;
    return fn();
  }
  throw std::logic_error("demo: command '" + name + "' is not built into this posture binary");
}

std::function<int()> setup_demo(CLI::App& sub) {
  auto o = std::make_shared<DemoOptions>();
  sub.add_option("--out", o->out, "Directory for the outputs (created if missing)")->capture_default_str();
  sub.add_flag("--no-viewer", o->no_viewer, "Do not write the HTML viewer pages");
  return [o]() {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(o->out, ec);
    if (ec) throw posture::InputError(o->out, "--out", "cannot create the directory: " + ec.message());
    const std::string d = o->out + "/";
    int worst = 0;
    auto step = [&worst](const std::string& name, const std::string& args) {
      const int rc = run_command(name, args);
      if (rc == posture::cli::kBadInput) throw std::runtime_error("demo step 'posture " + name + "' failed");
      worst = std::max(worst, rc);
    };
    step("figure", "--pose poses/squat.json");
    step("path", "\"Sit on Chair\" Stand");
    step("transit", "--from \"Sit on Chair\" --to Stand --scene scenes/chair_low_beam.json --avoid off --out " + d +
                        "sit_to_stand_no_avoidance.json");
    // Under the beam Stand cannot be met exactly (exit 1, by design: the figure stands as straight
    // as the beam allows); only bad input fails the demo here.
    if (run_command("transit", "--from \"Sit on Chair\" --to Stand --scene scenes/chair_low_beam.json --avoid full --out " +
                                   d + "sit_to_stand.json") == posture::cli::kBadInput)
      throw std::runtime_error("demo step 'posture transit' failed");
    step("convert", d + "sit_to_stand.json " + d + "sit_to_stand.bvh");
    step("reach", "--task tasks/fig8_reach.json --out " + d + "fig8_reach.json");
    if (!o->no_viewer) {
      try {
        step("view", d + "sit_to_stand.json --out " + d + "sit_to_stand.html");
        step("view", d + "sit_to_stand_no_avoidance.json --out " + d + "sit_to_stand_no_avoidance.html");
        step("view", d + "fig8_reach.json --out " + d + "fig8_reach.html");
      } catch (const posture::InputError& e) {
        // The viewer bundle is built only where Node.js was available at build time.
        std::cout << "demo: viewer pages skipped: " << e.what() << "\n";
      }
    }
    if (!posture::cli::global_options().quiet)
      std::cout << "\ndemo: outputs in " << o->out << " (open the .html files in a browser)\n";
    return worst;
  };
}

posture::cli::CommandRegistrar reg{
    "demo",
    "Run the main job on shipped data: the figure, one posture's forward kinematics, sit-to-stand under a low "
    "beam without and with collision avoidance, and the reach under a table; writes trajectories and viewer "
    "pages.\n"
    "Example: posture demo --out out/demo",
    setup_demo};

}  // namespace
