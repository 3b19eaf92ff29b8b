// CSV import: the "t,arc,<dofs...>" table trajectory_csv writes, back to a trajectory. See
// csv_import.hpp.
#include "posture/csv_import.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "posture/error.hpp"

namespace posture {

namespace {

// Splits one CSV record (RFC 4180 quoting; no newlines inside fields). Returns false on a bad quote.
bool split_record(const std::string& line, std::vector<std::string>& cells) {
  cells.clear();
  std::string cell;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cell += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cell += c;
      }
    } else if (c == '"') {
      if (!cell.empty() || was_quoted) return false;
      quoted = was_quoted = true;
    } else if (c == ',') {
      cells.push_back(std::move(cell));
      cell.clear();
      was_quoted = false;
    } else if (c != '\r' || i + 1 != line.size()) {
      if (was_quoted) return false;
      cell += c;
    }
  }
  if (quoted) return false;
  cells.push_back(std::move(cell));
  return true;
}

bool parse_number(const std::string& s, double& v) {
  const char* b = s.data();
  const char* e = s.data() + s.size();
  while (b < e && *b == ' ') ++b;
  while (e > b && e[-1] == ' ') --e;
  if (b < e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return b < e && r.ec == std::errc() && r.ptr == e && std::isfinite(v);
}

}  // namespace

Trajectory trajectory_from_csv(const std::string& text, const Figure& figure, const std::string& file) {
  auto fail = [&](int line, int column, const std::string& what) {
    std::string where = "line " + std::to_string(line);
    if (column > 0) where += ", column " + std::to_string(column);
    throw InputError(file, where, what);
  };
  std::istringstream in(text);
  std::string line;
  int n = 0;
  std::vector<std::string> cells;
  // Header.
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") != std::string::npos) break;
  }
  if (n == 0 || line.find_first_not_of(" \t\r") == std::string::npos)
    fail(1, 0, "is empty; a trajectory CSV starts with the header t,arc,<dof names>");
  if (line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);  // UTF-8 BOM from spreadsheets
  if (!split_record(line, cells)) fail(n, 0, "has an unbalanced quote in the header");
  const auto& names = figure.dof_names();
  const std::string who = "figure '" + figure.name + "'";
  if (cells.size() < 2 || cells[0] != "t" || cells[1] != "arc")
    fail(n, cells.empty() || cells[0] != "t" ? 1 : 2,
         "the header must start with t,arc (then the DOF names), found '" + (cells.empty() ? "" : cells[0]) +
             (cells.size() > 1 ? "," + cells[1] : "") + "'");
  if (cells.size() - 2 != names.size())
    fail(n, 0, "the header names " + std::to_string(cells.size() - 2) + " DOFs; " + who + " has " +
                   std::to_string(names.size()) + " (give the figure the motion was made for with --figure)");
  for (std::size_t i = 0; i < names.size(); ++i)
    if (cells[i + 2] != names[i])
      fail(n, static_cast<int>(i + 3), "is '" + cells[i + 2] + "' but DOF " + std::to_string(i) + " of " + who + " is '" +
                                           names[i] + "' (columns follow the figure's q order)");

  Trajectory tr;
  tr.figure = figure.source;
  tr.dof_names = names;
  const std::size_t width = names.size() + 2;
  double previous_t = -1.0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (!split_record(line, cells)) fail(n, 0, "has an unbalanced quote");
    if (cells.size() != width)
      fail(n, 0, "has " + std::to_string(cells.size()) + " fields; the header has " + std::to_string(width));
    TrajectoryFrame fr;
    if (!parse_number(cells[0], fr.t) || fr.t < 0)
      fail(n, 1, "t '" + cells[0] + "' is not a time in seconds >= 0");
    if (fr.t < previous_t) fail(n, 1, "t goes back in time (" + cells[0] + "); rows are in time order");
    previous_t = fr.t;
    fr.arc = cells[1];
    fr.q.resize(static_cast<Eigen::Index>(names.size()));
    for (std::size_t i = 0; i < names.size(); ++i)
      if (!parse_number(cells[i + 2], fr.q[static_cast<Eigen::Index>(i)]))
        fail(n, static_cast<int>(i + 3), names[i] + " '" + cells[i + 2] + "' is not a number");
    tr.frames.push_back(std::move(fr));
  }
  if (tr.frames.empty()) fail(n, 0, "has a header but no frames");
  if (tr.frames.size() > 1 && tr.frames.back().t > tr.frames.front().t) {
    double fps = static_cast<double>(tr.frames.size() - 1) / (tr.frames.back().t - tr.frames.front().t);
    if (std::abs(fps - std::round(fps)) < 1e-6 * fps) fps = std::round(fps);
    tr.fps = fps;
  }
  return tr;
}

Trajectory read_csv_trajectory(const std::string& path, const Figure& figure) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot be read (does the file exist?)");
  std::stringstream ss;
  ss << in.rdbuf();
  return trajectory_from_csv(ss.str(), figure, path);
}

}  // namespace posture
