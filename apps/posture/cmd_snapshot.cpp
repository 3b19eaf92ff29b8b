// posture snapshot: PNG pictures of chosen frames of a motion, rendered by the viewer page in
// headless Chromium (the same page `posture view` writes, opened with &ui=0): one browser session
// for all frames (chromium_session.hpp), the page's timeline moved from frame to frame.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>
#include <sstream>

#include "command.hpp"
#include "posture/atomic_file.hpp"
#include "posture/error.hpp"
#include "posture/trajectory_io.hpp"
#include "chromium_session.hpp"
#include "progress.hpp"
#include "viewer_page.hpp"

namespace {

namespace fs = std::filesystem;

struct SnapshotArgs {
  std::string motion, scene, figure, out, title;
  std::string frames = "0,mid,last";
  std::string size = "1280x720";
};

// "0,mid,last,12,-1" -> frame indices (negative counts from the end). Throws InputError on a bad item.
std::vector<int> parse_frames(const std::string& spec, int count) {
  std::vector<int> out;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "first") out.push_back(0);
    else if (item == "mid") out.push_back((count - 1) / 2);
    else if (item == "last") out.push_back(count - 1);
    else {
      std::size_t used = 0;
      int v = 0;
      try {
        v = std::stoi(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (item.empty() || used != item.size())
        throw posture::InputError("", "--frames", "'" + item + "' is not a frame; use numbers, first, mid or last");
      if (v < 0) v += count;
      if (v < 0 || v >= count)
        throw posture::InputError("", "--frames", "frame " + item + " is outside 0.." + std::to_string(count - 1));
      out.push_back(v);
    }
  }
  if (out.empty()) throw posture::InputError("", "--frames", "names no frame; e.g. --frames 0,mid,last");
  return out;
}

std::function<int()> setup_snapshot(CLI::App& sub) {
  auto args = std::make_shared<SnapshotArgs>();
  sub.add_option("motion", args->motion, "Trajectory to picture: .json, .bvh or .csv (with --figure, default human)")->required();
  sub.add_option("--scene", args->scene, "Scene file or shipped scene name (default: the one the motion names)");
  sub.add_option("--figure", args->figure, "Figure file or shipped name (default: the one the motion names)");
  sub.add_option("--frames", args->frames, "Frames to picture: numbers (negative from the end), first, mid, last")
      ->capture_default_str();
  sub.add_option("--size", args->size, "Picture size WIDTHxHEIGHT in pixels")->capture_default_str();
  sub.add_option("--title", args->title, "Caption (default: the motion file's name)");
  sub.add_option("-o,--out", args->out, "Directory to write the PNGs into (created if missing)")->required();
  return [args] {
    using namespace posture;
    int width = 0, height = 0;
    if (std::sscanf(args->size.c_str(), "%dx%d", &width, &height) != 2 || width < 16 || height < 16 || width > 8192 ||
        height > 8192)
      throw InputError("", "--size", "'" + args->size + "' is not WIDTHxHEIGHT (e.g. 1280x720)");
    const cli::Motion motion = cli::read_motion(args->motion, args->figure);
    const Trajectory& tr = motion.trajectory;
    const Figure& figure = motion.figure;
    const std::vector<int> frames = parse_frames(args->frames, static_cast<int>(tr.frames.size()));
    const auto scene = cli::scene_for(tr, args->scene);
    const std::string chromium = cli::chromium_path();
    if (chromium.empty())
      throw InputError("chromium", "", "headless Chromium is needed for snapshots; install it (scripts/setup --with-viewer)");
    cli::ViewOptions opt;
    opt.title = args->title.empty() ? args->motion : args->title;
    const std::string html = cli::viewer_html(cli::view_document(tr, figure, scene ? &*scene : nullptr, opt));

    std::error_code ec;
    fs::create_directories(args->out, ec);
    if (!fs::is_directory(args->out))
      throw InputError(args->out, "--out", "is not a directory and cannot be created");
    std::mt19937_64 rng(std::random_device{}());
    const fs::path work = fs::temp_directory_path() / ("posture-snapshot-" + std::to_string(getpid()) + "-" +
                                                      std::to_string(rng() % 1000000));
    fs::create_directories(work);
    struct Cleanup {
      fs::path p;
      ~Cleanup() {
        std::error_code e;
        fs::remove_all(p, e);
      }
    } cleanup{work};
    const fs::path page = work / "page.html";
    write_file_atomically(page.string(), html);

    const std::string stem = fs::path(args->motion).stem().string();
    cli::Progress bar("snapshot", frames.size() + 1);
    // One browser for every frame: open the page once, then move its timeline and take pictures.
    cli::ChromiumSession browser(chromium, width, height, (work / "profile").string());
    browser.open("file://" + fs::absolute(page).string() + "#frame=" + std::to_string(frames.front()) +
                 "&ui=0&w=" + std::to_string(width) + "&h=" + std::to_string(height));
    browser.evaluate(
        "new Promise((resolve, reject) => { const t0 = Date.now(); const check = () => {"
        " const failed = document.querySelector('body > pre');"
        " if (failed) reject(new Error(failed.textContent));"
        " else if (window.posture && window.posture.ready) resolve(true);"
        " else if (Date.now() - t0 > 60000) reject(new Error('the viewer did not start within 60 s'));"
        " else setTimeout(check, 20); }; check(); })");
    bar.step("page");
    std::vector<std::string> written;
    for (int f : frames) {
      char name[64];
      std::snprintf(name, sizeof name, "-frame%04d.png", f);
      const fs::path target = fs::path(args->out) / (stem + name);
      // Show the frame, then wait for two animation frames so the canvas holds it.
      const nlohmann::json shown = browser.evaluate(
          "(() => { const i = window.posture.setFrame(" + std::to_string(f) +
          "); return new Promise((r) => { let done = false; const fin = () => { if (!done) { done = true; r(i); } };"
          " requestAnimationFrame(() => requestAnimationFrame(fin)); setTimeout(fin, 500); }); })()");
      if (!shown.is_number_integer() || shown.get<int>() != f)
        throw std::runtime_error("the viewer page did not go to frame " + std::to_string(f));
      const std::string png = browser.screenshot_png();
      if (png.size() < 8 || png.compare(1, 3, "PNG") != 0)
        throw std::runtime_error("chromium (" + chromium + ") returned no picture for frame " + std::to_string(f));
      write_file_atomically(target.string(), png);
      written.push_back(target.string());
      bar.step("frame " + std::to_string(f));
    }
    bar.finish();
    if (!cli::global_options().quiet)
      for (const auto& w : written) std::cout << w << "\n";
    return static_cast<int>(cli::kOk);
  };
}

posture::cli::CommandRegistrar reg{
    "snapshot",
    "Write PNG pictures of chosen frames of a motion (the viewer page rendered in headless Chromium).\n"
    "Example: posture transit --from Stand --to Squat --out squat.json && posture snapshot squat.json --frames 0,mid,last --out pictures",
    setup_snapshot};

}  // namespace
