#pragma once
// One row of a benchmark suite's results (one problem × method × run) and its CSV form
// (DIR/results.csv of `posture bench`). Every suite writes the same columns; a column that does
// not apply to a suite is empty (NaN in memory). Units: seconds, metres, radians, m² (potential).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace posture::bench {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct BenchRow {
  std::string suite;        // "escape", "reach" or "distance"
  int problem = 0;          // index of the problem in the full suite (stable across shards)
  std::string family;       // problem family: "box", "pillar", ... ; distance: "scene_16"
  int difficulty = 0;       // graded difficulty (0 = easiest); distance: obstacle count
  std::string method;       // "RRTConnect", "analytic", "sensor_0.020", ...
  int run = 0;              // repetition index
  std::uint64_t seed = 0;   // seed of this run (derived from the suite seed, problem and run)
  int dofs = 0;             // joint-subspace dimension (escape, reach); figure DOFs (distance)
  bool solved = false;      // planning: goal reached; distance: evaluation done
  double time_s = kNaN;             // wall time of the run (planning) / of one evaluation (distance)
  double collision_checks = kNaN;   // validity-checker calls
  double cells_visited = kNaN;      // C-space cells expanded (grid search methods)
  double cells_checked_share = kNaN;  // share of the grid's cells that were collision-checked
  double path_length = kNaN;        // joint-space path length (rad)
  double min_clearance = kNaN;      // smallest distance along the path (m, capped at the horizon)
  double comfort = kNaN;            // 1 - mean over the path of the largest static torque ratio
  double obstacles = kNaN;          // obstacle count of the scene
  double spacing = kNaN;            // sensor spacing (m)
  double sensors = kNaN;            // sensor count
  double potential = kNaN;          // total potential reported by the method (m²)
  double potential_error = kNaN;    // |potential - analytic potential| (m²)
  double distance = kNaN;           // min distance reported (m)
  double distance_error = kNaN;     // |distance - analytic distance| (m); FCL: max over pairs
  double missed_collisions = kNaN;  // penetrating pairs (analytic) the method reports no potential for
  double penetrating_pairs = kNaN;  // penetrating pairs the analytic method sees
  double pairs = kNaN;              // pairs measured (FCL: pairs both libraries handle)
  double reference_time_s = kNaN;   // FCL rows: our distance() time on the same pairs
  double cpu_time_s = kNaN;         // planning: the run's thread CPU time (the timed part of time_s)
  std::string witness;      // escape: how the problem was proved solvable ("straight", "via", "RRTConnect")
};

/// Column names in CSV order (the text column `witness` last).
const std::vector<std::string>& csv_columns();
/// Columns that hold time measurements, wall clock or CPU (they differ between runs; everything
/// else is determined by the seed).
bool is_timing_column(const std::string& column);

/// CSV text (header + one line per row). Numbers are printed with 9 significant digits
/// (%.9g) so that a written and re-read file reproduces the same text.
std::string to_csv(const std::vector<BenchRow>& rows, bool with_timing = true);
/// Parses a results.csv; throws InputError(file, "line N column C", fix) on a malformed file.
std::vector<BenchRow> parse_csv(const std::string& text, const std::string& file);
std::vector<BenchRow> read_csv_file(const std::string& path);

/// Canonical order: suite, problem, method, run.
void sort_rows(std::vector<BenchRow>& rows);

}  // namespace posture::bench
