// results.csv: writing and reading benchmark rows.
#include "posture/bench_result.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstddef>
#include <fstream>
#include <optional>
#include <sstream>
#include <tuple>

#include "posture/error.hpp"

namespace posture::bench {
namespace {

struct DoubleColumn {
  const char* name;
  double BenchRow::*member;
};

constexpr DoubleColumn kDoubleColumns[] = {
    {"time_s", &BenchRow::time_s},
    {"collision_checks", &BenchRow::collision_checks},
    {"cells_visited", &BenchRow::cells_visited},
    {"cells_checked_share", &BenchRow::cells_checked_share},
    {"path_length", &BenchRow::path_length},
    {"min_clearance", &BenchRow::min_clearance},
    {"comfort", &BenchRow::comfort},
    {"obstacles", &BenchRow::obstacles},
    {"spacing", &BenchRow::spacing},
    {"sensors", &BenchRow::sensors},
    {"potential", &BenchRow::potential},
    {"potential_error", &BenchRow::potential_error},
    {"distance", &BenchRow::distance},
    {"distance_error", &BenchRow::distance_error},
    {"missed_collisions", &BenchRow::missed_collisions},
    {"penetrating_pairs", &BenchRow::penetrating_pairs},
    {"pairs", &BenchRow::pairs},
    {"reference_time_s", &BenchRow::reference_time_s},
    {"cpu_time_s", &BenchRow::cpu_time_s},
};

const char* const kLeadColumns[] = {"suite", "problem", "family", "difficulty", "method",
                                    "run",   "seed",    "dofs",   "solved"};

std::string format_number(double v) {
  if (std::isnan(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::vector<std::string> split_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  out.push_back(cell);
  return out;
}

}  // namespace

const std::vector<std::string>& csv_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c(std::begin(kLeadColumns), std::end(kLeadColumns));
    for (const auto& d : kDoubleColumns) c.emplace_back(d.name);
    c.emplace_back("witness");
    return c;
  }();
  return columns;
}

bool is_timing_column(const std::string& column) {
  return column == "time_s" || column == "reference_time_s" || column == "cpu_time_s";
}

std::string to_csv(const std::vector<BenchRow>& rows, bool with_timing) {
  std::ostringstream out;
  const auto& cols = csv_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << '\n';
  for (const BenchRow& r : rows) {
    out << r.suite << ',' << r.problem << ',' << r.family << ',' << r.difficulty << ',' << r.method << ','
        << r.run << ',' << r.seed << ',' << r.dofs << ',' << (r.solved ? 1 : 0);
    for (const auto& d : kDoubleColumns) {
      out << ',';
      if (with_timing || !is_timing_column(d.name)) out << format_number(r.*d.member);
    }
    out << ',' << r.witness << '\n';
  }
  return out.str();
}

std::vector<BenchRow> parse_csv(const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  const auto& cols = csv_columns();
  if (!std::getline(in, line))
    throw InputError(file, "line 1 (header)",
                     "not a posture bench results.csv header; expected the columns written by `posture bench`");
  // A file written before a column existed (cpu_time_s, 2026-12-14 session 13) still reads, with
  // that column empty (NaN), so older shards can be merged with newer ones.
  std::optional<std::size_t> missing;
  if (const auto header = split_line(line); header != cols) {
    std::vector<std::string> older = cols;
    const auto cpu = std::find(older.begin(), older.end(), std::string("cpu_time_s"));
    const std::size_t at = static_cast<std::size_t>(cpu - older.begin());
    if (cpu != older.end()) older.erase(cpu);
    if (header != older)
      throw InputError(file, "line 1 (header)",
                       "not a posture bench results.csv header; expected the columns written by `posture bench`");
    missing = at;
  }
  std::vector<BenchRow> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    auto cells = split_line(line);
    if (missing && cells.size() + 1 == cols.size())
      cells.insert(cells.begin() + static_cast<std::ptrdiff_t>(*missing), std::string());
    const std::string where = "line " + std::to_string(line_no);
    if (cells.size() != cols.size())
      throw InputError(file, where,
                       "has " + std::to_string(cells.size()) + " cells, expected " + std::to_string(cols.size()) +
                           "; regenerate the file with `posture bench`");
    auto fail = [&](std::size_t c, const std::string& what) -> void {
      throw InputError(file, where + " column " + cols[c], "'" + cells[c] + "' is not " + what);
    };
    auto to_int = [&](std::size_t c) {
      try {
        std::size_t pos = 0;
        long long v = std::stoll(cells[c], &pos);
        if (pos != cells[c].size()) fail(c, "an integer");
        return v;
      } catch (const std::logic_error&) {
        fail(c, "an integer");
      }
      return 0LL;
    };
    BenchRow r;
    r.suite = cells[0];
    if (r.suite != "escape" && r.suite != "reach" && r.suite != "distance") fail(0, "escape, reach or distance");
    r.problem = int(to_int(1));
    r.family = cells[2];
    r.difficulty = int(to_int(3));
    r.method = cells[4];
    if (r.method.empty()) fail(4, "a method name");
    r.run = int(to_int(5));
    try {
      std::size_t pos = 0;
      r.seed = std::stoull(cells[6], &pos);
      if (pos != cells[6].size()) fail(6, "an unsigned integer");
    } catch (const std::logic_error&) {
      fail(6, "an unsigned integer");
    }
    r.dofs = int(to_int(7));
    const auto solved = to_int(8);
    if (solved != 0 && solved != 1) fail(8, "0 or 1");
    r.solved = solved == 1;
    std::size_t c = 9;
    for (const auto& d : kDoubleColumns) {
      if (cells[c].empty()) {
        r.*d.member = kNaN;
      } else {
        try {
          std::size_t pos = 0;
          r.*d.member = std::stod(cells[c], &pos);
          if (pos != cells[c].size()) fail(c, "a number");
        } catch (const std::logic_error&) {
          fail(c, "a number");
        }
      }
      ++c;
    }
    r.witness = cells[c];
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<BenchRow> read_csv_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the file; give a results.csv written by `posture bench`");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_csv(ss.str(), path);
}

void sort_rows(std::vector<BenchRow>& rows) {
  std::stable_sort(rows.begin(), rows.end(), [](const BenchRow& a, const BenchRow& b) {
    return std::tie(a.suite, a.problem, a.method, a.run) < std::tie(b.suite, b.problem, b.method, b.run);
  });
}

}  // namespace posture::bench
