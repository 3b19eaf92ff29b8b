// posture matrix: print the transition matrix of the posture graph (paper Fig. 3).
#include <iostream>

#include "command.hpp"
#include "posture/graph_file.hpp"
#include "posture/transition_matrix.hpp"

namespace {

std::function<int()> setup_matrix(CLI::App& sub) {
  auto graph_file = std::make_shared<std::string>("graphs/paper.json");
  sub.add_option("--graph", *graph_file, "Posture-graph file (default: the paper's graph, graphs/paper.json)");
  return [graph_file] {
    const posture::PostureGraph graph = posture::load_posture_graph(posture::cli::data_path(*graph_file));
    const posture::TransitionMatrix matrix(graph);
    std::cout << matrix.format();
    return int(posture::cli::kOk);
  };
}

posture::cli::CommandRegistrar reg{
    "matrix",
    "Print the posture transition matrix (rows: initial posture, columns: final) with the key of names.\n"
    "Example: posture matrix --graph graphs/with_sit_on_heels.json",
    setup_matrix};

}  // namespace
