// Outputs of a benchmark run: summary.md, SVG plots, OMPL benchmark logs, manifest, results.csv.
#include "posture/bench_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "posture/atomic_file.hpp"
#include "posture/bench_stats.hpp"
#include "posture/bench_svg.hpp"
#include "posture/error.hpp"
#include "posture/json_input.hpp"

namespace posture::bench {
namespace {

std::string fmt(double v, const char* f = "%.3g") {
  if (std::isnan(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string pct(double v) { return std::isnan(v) ? "–" : fmt(100.0 * v, "%.1f") + " %"; }

bool is_planning(const std::string& suite) { return suite == "escape" || suite == "reach"; }

// How many distinct problems `rows` cover.
std::size_t distinct_problems(const std::vector<BenchRow>& rows) {
  std::vector<int> ids;
  for (const auto& r : rows) ids.push_back(r.problem);
  std::sort(ids.begin(), ids.end());
  return std::size_t(std::unique(ids.begin(), ids.end()) - ids.begin());
}

std::string planning_table(const std::vector<BenchRow>& rows, double time_limit, bool reach) {
  std::ostringstream o;
  o << "| method | runs | solved | solved ≤ " << fmt(time_limit, "%g")
    << " s | median time (s) | p95 time (s) | median checks | p95 checks | median cells | median path (rad) | median "
       "min clearance (m) | median comfort |"
    << (reach ? " median share of cells checked |" : "") << "\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    << (reach ? "---|" : "") << "\n";
  for (const auto& m : methods_of(rows)) {
    const auto n = column_values(rows, "solved", m).size();
    o << "| " << m << " | " << n << " | " << pct(success_rate(rows, m)) << " | "
      << pct(success_within(rows, m, time_limit)) << " | " << fmt(median(column_values(rows, "time_s", m))) << " | "
      << fmt(percentile(column_values(rows, "time_s", m), 95)) << " | "
      << fmt(median(column_values(rows, "collision_checks", m)), "%.0f") << " | "
      << fmt(percentile(column_values(rows, "collision_checks", m), 95), "%.0f") << " | "
      << fmt(median(column_values(rows, "cells_visited", m)), "%.0f") << " | "
      << fmt(median(column_values(rows, "path_length", m, true))) << " | "
      << fmt(median(column_values(rows, "min_clearance", m, true))) << " | "
      << fmt(median(column_values(rows, "comfort", m, true))) << " |";
    if (reach) o << " " << fmt(100.0 * median(column_values(rows, "cells_checked_share", m)), "%.2g") << " % |";
    o << "\n";
  }
  o << "\nTimes over all runs (unsolved runs count with the time they used); path length, clearance and comfort "
       "over solved runs.\n";
  return o.str();
}

/// Success per witness source (escape): how each method fares on the problems proved solvable
/// by the straight way, by via paths, or by a planner's long run (which leans towards it).
std::string witness_table(const std::vector<BenchRow>& rows) {
  std::map<std::string, std::vector<BenchRow>> by_source;
  for (const auto& r : rows)
    if (!r.witness.empty()) by_source[r.witness].push_back(r);
  if (by_source.empty()) return "";
  const auto methods = methods_of(rows);
  std::ostringstream o;
  o << "\nSolved per witness source (how the generator proved the problem solvable):\n\n| witness | problems |";
  for (const auto& m : methods) o << " " << m << " |";
  o << "\n|---|---|";
  for (std::size_t i = 0; i < methods.size(); ++i) o << "---|";
  o << "\n";
  for (const auto& [source, part] : by_source) {
    o << "| " << source << " | " << distinct_problems(part) << " |";
    for (const auto& m : methods) o << " " << pct(success_rate(part, m)) << " |";
    o << "\n";
  }
  return o.str();
}

/// Each method against `reference` on the problems both solve (run 0 of each): medians of time,
/// checks and path length, and the share of those problems it solved faster.
std::string versus_table(const std::vector<BenchRow>& rows, const std::string& reference) {
  std::map<int, const BenchRow*> ref;
  for (const auto& r : rows)
    if (r.method == reference && r.run == 0 && r.solved) ref[r.problem] = &r;
  if (ref.empty()) return "";
  std::ostringstream o;
  o << "\nAgainst " << reference << " on the problems both solve (medians; faster: share of those problems with the "
       "lower time; CPU: the run's thread CPU time):\n\n| method | problems | time (s) | " << reference
    << " time (s) | faster | CPU (s) | " << reference << " CPU (s) | checks | " << reference << " checks | path (rad) | "
    << reference << " path (rad) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : methods_of(rows)) {
    if (m == reference) continue;
    std::vector<double> t, tr, u, ur, c, cr, l, lr;
    int faster = 0;
    for (const auto& r : rows) {
      if (r.method != m || r.run != 0 || !r.solved) continue;
      const auto it = ref.find(r.problem);
      if (it == ref.end()) continue;
      t.push_back(r.time_s), tr.push_back(it->second->time_s);
      u.push_back(r.cpu_time_s), ur.push_back(it->second->cpu_time_s);
      c.push_back(r.collision_checks), cr.push_back(it->second->collision_checks);
      l.push_back(r.path_length), lr.push_back(it->second->path_length);
      faster += r.time_s < it->second->time_s ? 1 : 0;
    }
    if (t.empty()) continue;
    o << "| " << m << " | " << t.size() << " | " << fmt(median(t)) << " | " << fmt(median(tr)) << " | "
      << pct(double(faster) / double(t.size())) << " | " << fmt(median(u)) << " | " << fmt(median(ur)) << " | "
      << fmt(median(c), "%.0f") << " | " << fmt(median(cr), "%.0f")
      << " | " << fmt(median(l)) << " | " << fmt(median(lr)) << " |\n";
  }
  return o.str();
}

std::string distance_table(const std::vector<BenchRow>& rows) {
  std::ostringstream o;
  o << "| method | evaluations | median time (ms) | p95 time (ms) | median potential error (m²) | p95 potential error "
       "(m²) | median distance error (mm) | p95 distance error (mm) | missed collisions / penetrating pairs |\n"
       "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : methods_of(rows)) {
    if (m == "fcl") continue;
    auto t = column_values(rows, "time_s", m);
    for (auto& v : t) v *= 1e3;
    auto de = column_values(rows, "distance_error", m);
    for (auto& v : de) v *= 1e3;
    const auto missed = column_values(rows, "missed_collisions", m);
    const auto pen = column_values(rows, "penetrating_pairs", m);
    double sm = 0, sp = 0;
    for (double v : missed) sm += v;
    for (double v : pen) sp += v;
    o << "| " << m << " | " << column_values(rows, "solved", m).size() << " | " << fmt(median(t)) << " | "
      << fmt(percentile(t, 95)) << " | " << fmt(median(column_values(rows, "potential_error", m))) << " | "
      << fmt(percentile(column_values(rows, "potential_error", m), 95)) << " | " << fmt(median(de)) << " | "
      << fmt(percentile(de, 95)) << " | " << fmt(sm, "%.0f") << " / " << fmt(sp, "%.0f") << " |\n";
  }
  // The spacing at which sensors match analytic accuracy.
  struct Spacing {
    double spacing, p95_error, missed, median_time;
  };
  std::vector<Spacing> sp;
  for (const auto& m : methods_of(rows)) {
    if (m.rfind("sensor_", 0) != 0) continue;
    const auto s = column_values(rows, "spacing", m);
    double missed = 0;
    for (double v : column_values(rows, "missed_collisions", m)) missed += v;
    sp.push_back({s.empty() ? kNaN : s.front(), percentile(column_values(rows, "distance_error", m), 95), missed,
                  median(column_values(rows, "time_s", m))});
  }
  std::sort(sp.begin(), sp.end(), [](const Spacing& a, const Spacing& b) { return a.spacing > b.spacing; });
  const double tolerance = 1e-3;
  const Spacing* match = nullptr;
  for (const auto& s : sp)
    if (s.p95_error <= tolerance && s.missed == 0) {
      match = &s;
      break;
    }
  const double analytic_time = median(column_values(rows, "time_s", "analytic"));
  o << "\nSensors match analytic accuracy (95th percentile of the distance error ≤ 1 mm and no missed collision) ";
  if (match)
    o << "from spacing " << fmt(match->spacing, "%g") << " m: median time " << fmt(match->median_time * 1e3)
      << " ms against " << fmt(analytic_time * 1e3) << " ms for analytic ("
      << fmt(match->median_time / analytic_time, "%.2f") << "×).\n";
  else
    o << "at none of the spacings tested (finest: " << (sp.empty() ? "–" : fmt(sp.back().spacing, "%g") + " m")
      << "); analytic median time " << fmt(analytic_time * 1e3) << " ms.\n";
  // FCL.
  const auto fcl_time = column_values(rows, "time_s", "fcl");
  if (!fcl_time.empty()) {
    double ours = 0, theirs = 0, pairs = 0, max_err = 0;
    for (const auto& r : rows) {
      if (r.method != "fcl" || std::isnan(r.time_s) || std::isnan(r.reference_time_s)) continue;
      ours += r.reference_time_s;
      theirs += r.time_s;
      pairs += std::isnan(r.pairs) ? 0 : r.pairs;
      if (!std::isnan(r.distance_error)) max_err = std::max(max_err, r.distance_error);
    }
    o << "\nFCL (GJK/EPA via libccd, signed distance) on the " << fmt(pairs, "%.0f")
      << " body–obstacle pairs both libraries handle (convex hand parts against spheres, capsules, cylinders, boxes "
         "and convex obstacles): our distance() takes "
      << fmt(ours * 1e3) << " ms against FCL's " << fmt(theirs * 1e3) << " ms (time ratio ours/FCL "
      << fmt(theirs > 0 ? ours / theirs : kNaN, "%.2f") << "); largest |distance difference| "
      << fmt(max_err * 1e3) << " mm.\n";
  }
  return o.str();
}

std::string log_name(const std::string& method) {
  std::string s;
  for (char c : method) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  return s;
}

std::string log_value(double v) {
  if (std::isnan(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

std::string summary_markdown(const std::vector<BenchRow>& rows, const RunInfo& info) {
  std::ostringstream o;
  o << "# posture bench summary\n\nSeed " << info.seed << (info.quick ? ", quick suite" : ", full suite");
  if (info.shard_count > 1) o << ", shard " << info.shard_index << "/" << info.shard_count;
  o << "; started " << info.started << " on " << info.host << "; " << fmt(info.total_seconds, "%.1f") << " s.\n";
  for (const auto& suite : info.suites) {
    const auto r = rows_of_suite(rows, suite);
    const std::size_t problems = distinct_problems(r);
    o << "\n## " << suite << " (" << problems << " problems, " << r.size() << " rows)\n\n";
    if (is_planning(suite)) {
      o << "Budget per run: " << info.check_budget << " collision checks, wall-clock cap "
        << fmt(info.time_limit, "%g") << " s.\n\n";
      o << planning_table(r, info.time_limit, suite == "reach");
      o << versus_table(r, "RRTConnect");
      o << witness_table(r);
    } else {
      o << distance_table(r);
    }
  }
  return o.str();
}

std::string ompl_log(const std::vector<BenchRow>& all_rows, const RunInfo& info, const std::string& suite,
                     const std::string& setup) {
  const auto rows = rows_of_suite(all_rows, suite);
  std::ostringstream o;
  o << "OMPL version 1.5.2\n"
    << "Experiment posture_bench_" << suite << "\n"
    << "Running on " << (info.host.empty() ? "UNKNOWN" : info.host) << "\n"
    << "Starting at " << (info.started.empty() ? "UNKNOWN" : info.started) << "\n"
    << "<<<|\n" << setup << (setup.empty() || setup.back() != '\n' ? "\n" : "") << "|>>>\n"
    << "<<<|\nposture bench " << suite << (info.quick ? " --quick" : "") << "\n|>>>\n"
    << (info.seed & 0x7fffffffULL) << " is the random seed\n"
    << info.time_limit << " seconds per run\n"
    << "0 MB per run\n";
  const auto methods = methods_of(rows);
  std::size_t max_runs = 0;
  for (const auto& m : methods) max_runs = std::max(max_runs, column_values(rows, "solved", m).size());
  o << max_runs << " runs per planner\n"
    << info.total_seconds << " seconds spent to collect the data\n"
    << "1 enum type\n"
    << "status|Unknown status|Invalid start|Invalid goal|Unrecognized goal type|Timeout|Approximate solution|Exact "
       "solution|Crashed|Aborted\n"
    << methods.size() << " planners\n";
  static const char* const kProps[] = {"collision_checks", "cells_visited", "cells_checked_share", "path_length",
                                       "min_clearance", "comfort", "obstacles", "spacing", "sensors", "potential",
                                       "potential_error", "distance", "distance_error", "missed_collisions",
                                       "penetrating_pairs", "pairs", "reference_time_s"};
  for (const auto& m : methods) {
    const bool ompl = m == "RRTConnect" || m == "PRM" || m == "KPIECE1";
    o << (ompl ? "geometric_" : "posture_") << log_name(m) << "\n"
      << "1 common properties\n"
      << "method = " << m << "\n";
    o << (6 + std::size(kProps)) << " properties for each run\n"
      << "problem INTEGER\ndifficulty INTEGER\nrun INTEGER\ntime REAL\nsolved BOOLEAN\nstatus ENUM\n";
    for (const char* p : kProps) o << p << " REAL\n";
    std::vector<const BenchRow*> runs;
    for (const auto& r : rows)
      if (r.method == m) runs.push_back(&r);
    o << runs.size() << " runs\n";
    for (const BenchRow* r : runs) {
      o << r->problem << "; " << r->difficulty << "; " << r->run << "; " << log_value(r->time_s) << "; "
        << (r->solved ? 1 : 0) << "; " << (r->solved ? 6 : 4) << "; ";
      for (const char* p : kProps) o << log_value(column_value(*r, p)) << "; ";
      o << "\n";
    }
    o << ".\n";
  }
  return o.str();
}

std::vector<std::pair<std::string, std::string>> suite_plots(const std::vector<BenchRow>& all_rows,
                                                             const std::string& suite, double time_limit) {
  const auto rows = rows_of_suite(all_rows, suite);
  std::vector<std::pair<std::string, std::string>> out;
  const auto methods = methods_of(rows);
  if (rows.empty()) return out;
  if (is_planning(suite)) {
    SvgChart success(suite + ": success rate against time budget", "time budget (s)", "solved (%)");
    success.set_log_x(true);
    double lo = 1e9;
    for (double t : column_values(rows, "time_s", "", true)) lo = std::min(lo, t);
    lo = std::pow(10.0, std::floor(std::log10(std::max(std::min(lo, time_limit), 1e-6))));
    const double hi = std::max(time_limit, lo * 10);
    success.set_x_range(lo, hi);
    success.set_y_range(0, 100);
    for (const auto& m : methods) {
      SvgSeries s{m, {}, true, false};
      for (int i = 0; i <= 60; ++i) {
        const double t = lo * std::pow(hi / lo, double(i) / 60.0);
        s.points.emplace_back(t, 100.0 * success_within(rows, m, t));
      }
      success.add_series(std::move(s));
    }
    out.emplace_back(suite + "_success.svg", success.render());
  }
  SvgChart times(suite + (is_planning(suite) ? ": planning time per run" : ": time per pose evaluation"), "method",
                 "time (s)");
  times.set_log_y(true);
  for (const auto& m : methods) {
    const auto t = column_values(rows, "time_s", m);
    SvgBox b{m, percentile(t, 0), percentile(t, 25), percentile(t, 50), percentile(t, 75), percentile(t, 100), t.size()};
    times.add_box(b);
  }
  out.emplace_back(suite + "_time.svg", times.render(std::max(720, 110 * int(methods.size()) + 280)));
  if (suite == "distance") {
    SvgChart err("distance: error against time as sensor spacing varies", "median time per evaluation (s)",
                 "distance error (mm)");
    err.set_log_x(true);
    SvgSeries med{"median error, sensors", {}, false, true}, p95{"p95 error, sensors", {}, false, true},
        ana{"analytic (reference)", {}, false, true};
    std::vector<std::tuple<double, double, double>> pts;  // time, median, p95
    for (const auto& m : methods) {
      if (m.rfind("sensor_", 0) != 0) continue;
      auto e = column_values(rows, "distance_error", m);
      for (auto& v : e) v *= 1e3;
      pts.emplace_back(median(column_values(rows, "time_s", m)), median(e), percentile(e, 95));
    }
    std::sort(pts.begin(), pts.end());
    for (const auto& [t, m, p] : pts) {
      med.points.emplace_back(t, m);
      p95.points.emplace_back(t, p);
    }
    ana.points.emplace_back(median(column_values(rows, "time_s", "analytic")), 0.0);
    err.add_series(med);
    err.add_series(p95);
    err.add_series(ana);
    out.emplace_back("distance_error.svg", err.render());
  }
  return out;
}

std::string manifest_json(const RunInfo& info) {
  nlohmann::json j;
  j["format"] = "posture-bench-manifest";
  j["version"] = 1;
  j["suites"] = info.suites;
  j["seed"] = info.seed;
  j["quick"] = info.quick;
  j["shard"] = {info.shard_index, info.shard_count};
  j["time_limit"] = info.time_limit;
  j["check_budget"] = info.check_budget;
  j["neutral_witness_checks"] = info.neutral_witness_checks;
  j["total_seconds"] = info.total_seconds;
  j["host"] = info.host;
  j["started"] = info.started;
  j["setup"] = info.setup;
  return j.dump(2) + "\n";
}

RunInfo read_manifest(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  const JsonField root(j, path);
  if (root["format"].string() != "posture-bench-manifest")
    root["format"].fail("is not \"posture-bench-manifest\"; give a directory written by `posture bench`");
  RunInfo info;
  info.suites = root["suites"].strings();
  for (const auto& s : info.suites)
    if (s != "escape" && s != "reach" && s != "distance") root["suites"].fail("unknown suite '" + s + "'");
  const JsonField seed = root["seed"];
  if (!seed.value().is_number_unsigned()) seed.fail("must be a non-negative integer");
  info.seed = seed.value().get<std::uint64_t>();
  info.quick = root["quick"].boolean();
  const JsonField shard = root["shard"];
  if (shard.size() != 2) shard.fail("must be [K, N]");
  info.shard_index = shard[0].integer();
  info.shard_count = shard[1].integer();
  info.time_limit = root["time_limit"].positive();
  info.check_budget = root["check_budget"].integer();
  // Written since session 10; older manifests ran without the neutral witness.
  if (root.has("neutral_witness_checks")) info.neutral_witness_checks = root["neutral_witness_checks"].integer();
  info.total_seconds = root["total_seconds"].non_negative();
  info.host = root["host"].string();
  info.started = root["started"].string();
  info.setup = root["setup"].strings();
  if (info.setup.size() != info.suites.size()) root["setup"].fail("needs one entry per suite");
  return info;
}

void write_outputs(const std::string& dir, const std::vector<BenchRow>& rows, const RunInfo& info) {
  std::filesystem::create_directories(dir);
  const std::filesystem::path d(dir);
  for (std::size_t i = 0; i < info.suites.size(); ++i) {
    const auto& s = info.suites[i];
    for (const auto& [name, svg] : suite_plots(rows, s, info.time_limit)) write_file_atomically((d / name).string(), svg);
    write_file_atomically((d / (s + ".log")).string(), ompl_log(rows, info, s, info.setup[i]));
  }
  write_file_atomically((d / "summary.md").string(), summary_markdown(rows, info));
  write_file_atomically((d / "manifest.json").string(), manifest_json(info));
  // results.csv last: its presence means the run finished.
  write_file_atomically((d / "results.csv").string(), to_csv(rows));
}

}  // namespace posture::bench
