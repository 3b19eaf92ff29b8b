#pragma once
// One CLI command = one translation unit that defines a registrar:
//
//   static posture::cli::CommandRegistrar reg{"figure", "Print a figure's summary", setup_figure};
//
// where setup_figure(CLI::App& sub) adds the options and sets sub.callback / returns the run
// function. Commands are registered in static initialisation and added to the app sorted by name.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace posture::cli {

/// Exit codes of the tool.
enum ExitCode : int { kOk = 0, kGoalNotReached = 1, kBadInput = 2 };

/// Options shared by every command.
struct GlobalOptions {
  bool quiet = false;
  bool verbose = false;
};
const GlobalOptions& global_options();

/// A command's setup adds its options to `sub` and returns the function that runs it (the
/// function returns the exit code; it may throw posture::InputError for bad input).
using CommandSetup = std::function<std::function<int()>(CLI::App& sub)>;

struct CommandInfo {
  std::string name;
  std::string description;  // first line: what it does; later lines: an example that runs as written
  CommandSetup setup;
};

std::vector<CommandInfo>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::string description, CommandSetup setup) {
    command_registry().push_back({std::move(name), std::move(description), std::move(setup)});
  }
};

/// Path of the shipped data directory (data/ in the source tree, or $POSTURE_DATA).
std::string data_dir();
/// Resolve "figures/human.json"-style paths: as given if it exists, else relative to data_dir(); a
/// bare name ("low_beam", "human") is the shipped file of that name (see main.cpp; InputError if ambiguous).
std::string data_path(const std::string& path);

}  // namespace posture::cli
