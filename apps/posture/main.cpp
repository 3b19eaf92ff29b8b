// posture: move an articulated human figure between postures without collisions.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <vector>

#include "command.hpp"
#include "posture/error.hpp"

namespace posture::cli {

namespace {
GlobalOptions g_options;
}

const GlobalOptions& global_options() { return g_options; }

std::vector<CommandInfo>& command_registry() {
  static std::vector<CommandInfo> registry;
  return registry;
}

std::string data_dir() {
  if (const char* env = std::getenv("POSTURE_DATA"); env && *env) return env;
  return POSTURE_DATA_DIR;
}

std::string data_path(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::exists(path)) return path;
  fs::path p(path);
  if (p.is_relative()) {
    fs::path in_data = fs::path(data_dir()) / p;
    if (fs::exists(in_data)) return in_data.string();
    // A bare name ("low_beam", "human", "fig8_reach"): the shipped .json file of that name in any
    // data directory, or else the one whose name contains it as whole words (low_beam ->
    // scenes/chair_low_beam.json). Two or more candidates: say which, rather than guess.
    if (p.parent_path().empty()) {
      const std::string name = p.extension() == ".json" ? p.stem().string() : p.filename().string();
      std::vector<std::string> exact, words;
      std::error_code ec;
      for (const auto& dir : fs::directory_iterator(data_dir(), ec)) {
        if (!dir.is_directory()) continue;
        for (const auto& f : fs::directory_iterator(dir.path(), ec)) {
          if (!f.is_regular_file() || f.path().extension() != ".json") continue;
          const std::string stem = f.path().stem().string();
          const std::string rel = (dir.path().filename() / f.path().filename()).string();
          if (stem == name) exact.push_back(rel);
          else if (("_" + stem + "_").find("_" + name + "_") != std::string::npos) words.push_back(rel);
        }
      }
      const auto& found = exact.empty() ? words : exact;
      if (found.size() == 1) return (fs::path(data_dir()) / found.front()).string();
      if (found.size() > 1) {
        std::vector<std::string> sorted = found;
        std::sort(sorted.begin(), sorted.end());
        std::string list;
        for (const auto& f : sorted) list += (list.empty() ? "" : ", ") + f;
        throw posture::InputError(path, "", "names several shipped files (" + list + "); give one of them");
      }
    }
  }
  return path;  // let the loader report the missing file by the name the user gave
}

}  // namespace posture::cli

int main(int argc, char** argv) {
  using namespace posture::cli;
  CLI::App app{"posture: moves an articulated human figure between postures (stand, squat, sit, kneel, crawl,\n"
               "prone, supine) without passing through itself or its surroundings (after Badler et al. 1994).\n"
               "Shipped data (figures, scenes, the posture graph) is found in " + data_dir() +
               "; relative paths are looked up there too."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("posture 0.1.0"));
  app.add_flag("-q,--quiet", g_options.quiet, "No progress bars or informational messages");
  app.add_flag("-v,--verbose", g_options.verbose, "More detail on what is being done");

  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::function<int()> run;
  for (auto& info : registry) {
    CLI::App* sub = app.add_subcommand(info.name, info.description);
    sub->fallthrough();
    auto fn = info.setup(*sub);
    sub->callback([&run, fn] { run = fn; });
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "posture: error: " << e.what() << " (see posture --help)\n";
    return kBadInput;
  }
  try {
    return run ? run() : kBadInput;
  } catch (const posture::InputError& e) {
    std::cerr << "posture: error: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "posture: error: " << e.what() << "\n";
    return kBadInput;
  }
}
