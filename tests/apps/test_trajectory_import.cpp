// Reading BVH and CSV back: JSON -> BVH -> JSON and JSON -> CSV -> JSON give every DOF of every
// frame within the file's printed precision, and a file of another skeleton, with the wrong
// channels or with broken rows is one error naming the file and the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>

#include "apps/test_motion.hpp"
#include "posture/bvh_import.hpp"
#include "posture/csv_import.hpp"
#include "posture/error.hpp"
#include "posture/trajectory_io.hpp"

namespace fs = std::filesystem;
using namespace posture;

namespace {

const Figure& human() {
  static const Figure f = load_figure(test::data_file("figures/human.json"));
  return f;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("posture-test-import-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The BVH writes 10 significant digits: an angle of up to 1000 degrees is off by at most
// 5e-7 degrees (9e-9 rad), a position of up to 100 m by 5e-9 m.
constexpr double kBvhTolerance = 1e-8;

InputError bvh_error(const std::string& text) {
  try {
    trajectory_from_bvh(text, human(), "edited.bvh");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return InputError("", "", "");
}

InputError csv_error(const std::string& text) {
  try {
    trajectory_from_csv(text, human(), "edited.csv");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return InputError("", "", "");
}

// 1-based number of the line of `text` that contains `needle` (first occurrence).
int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return at == std::string::npos ? -1 : 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

}  // namespace

TEST(BvhImport, JsonToBvhToJsonGivesEveryDofOfEveryFrame) {
  const Figure& fig = human();
  const Trajectory tr = test::make_test_trajectory(fig, 25);
  const fs::path d = temp_dir("bvh");
  write_trajectory(tr, fig, (d / "m.json").string());
  write_trajectory(read_trajectory((d / "m.json").string()), fig, (d / "m.bvh").string());
  const Trajectory bvh = read_trajectory((d / "m.bvh").string(), fig);
  write_trajectory(bvh, fig, (d / "back.json").string());
  const Trajectory back = read_trajectory((d / "back.json").string());
  EXPECT_EQ(back.dof_names, fig.dof_names());
  EXPECT_EQ(back.fps, 30.0) << "Frame Time 0.03333333333 is 30 fps";
  EXPECT_EQ(back.figure, fig.source);
  ASSERT_EQ(back.frames.size(), tr.frames.size());
  double worst = 0;
  for (std::size_t f = 0; f < tr.frames.size(); ++f) {
    EXPECT_EQ(back.frames[f].t, tr.frames[f].t);
    for (int k = 0; k < fig.dof_count(); ++k) {
      const double e = std::abs(back.frames[f].q[k] - tr.frames[f].q[k]);
      worst = std::max(worst, e);
      EXPECT_LT(e, kBvhTolerance) << "frame " << f << " " << fig.dof_names()[k];
    }
  }
  EXPECT_GT(worst, 0.0) << "ten digits are not exact; this checks the tolerance is the real one";
}

// The thumbs' first joints are Euler channels: their two DOFs each come back from the rotation,
// also where an angle sits near its limit.
TEST(BvhImport, EulerJointsSolveBackToTheirDofsAcrossTheRange) {
  const Figure& fig = human();
  Trajectory tr;
  tr.figure = fig.source;
  tr.dof_names = fig.dof_names();
  const std::vector<std::string> names = {"left_thumb_cmc_flex", "left_thumb_cmc_abduct", "right_thumb_cmc_flex",
                                          "right_thumb_cmc_abduct"};
  for (int f = 0; f < 21; ++f) {
    TrajectoryFrame fr;
    fr.t = f / 30.0;
    fr.q = fig.neutral();
    const double s = f / 20.0;
    for (const auto& n : names) {
      const int i = fig.dof_index(n);
      fr.q[i] = fig.q_min()[i] + s * (fig.q_max()[i] - fig.q_min()[i]);
    }
    tr.frames.push_back(fr);
  }
  const Trajectory back = trajectory_from_bvh(trajectory_bvh(tr, fig), fig, "thumbs.bvh");
  for (int f = 0; f < 21; ++f)
    for (const auto& n : names) {
      const int i = fig.dof_index(n);
      EXPECT_NEAR(back.frames[f].q[i], tr.frames[f].q[i], kBvhTolerance) << n << " frame " << f;
    }
}

TEST(CsvImport, JsonToCsvToJsonIsExact) {
  const Figure& fig = human();
  Trajectory tr = test::make_test_trajectory(fig, 17);
  tr.frames[3].arc = "a, \"quoted\"";  // a field that needs CSV quoting
  const fs::path d = temp_dir("csv");
  write_trajectory(tr, fig, (d / "m.json").string());
  write_trajectory(read_trajectory((d / "m.json").string()), fig, (d / "m.csv").string());
  write_trajectory(read_trajectory((d / "m.csv").string(), fig), fig, (d / "back.json").string());
  const Trajectory back = read_trajectory((d / "back.json").string());
  EXPECT_EQ(back.fps, 30.0);
  ASSERT_EQ(back.frames.size(), tr.frames.size());
  for (std::size_t f = 0; f < tr.frames.size(); ++f) {
    EXPECT_EQ(back.frames[f].t, tr.frames[f].t);
    EXPECT_EQ(back.frames[f].arc, tr.frames[f].arc);
    for (int k = 0; k < fig.dof_count(); ++k) EXPECT_EQ(back.frames[f].q[k], tr.frames[f].q[k]);  // 17 digits
  }
}

TEST(BvhImport, AnotherSkeletonOrWrongChannelsNameTheJointAndLine) {
  const Figure& fig = human();
  const std::string good = trajectory_bvh(test::make_test_trajectory(fig, 4), fig);
  ASSERT_NO_THROW(trajectory_from_bvh(good, fig, "good.bvh"));
  // A joint the figure does not have (a Mixamo-style name), a joint with one channel instead of
  // posture's three (the count is wrong for that joint), a different limb length.
  auto edit_after = [&](const std::string& text, const std::string& joint, const std::string& key,
                        const std::string& replacement) {
    const auto at = text.find(joint);
    const auto k = text.find(key, at);
    const auto eol = text.find('\n', k);
    std::string out = text;
    out.replace(k, eol - k, replacement);
    return out;
  };
  const std::string renamed = replace_once(good, "JOINT left_shank", "JOINT LeftLeg");
  const std::string channels = edit_after(good, "JOINT left_shank", "CHANNELS", "CHANNELS 1 Xrotation");
  const std::string offset = edit_after(good, "JOINT left_shank", "OFFSET", "OFFSET 0 -0.5 0");
  for (const auto& [text, words] : {std::pair{renamed, std::string("'LeftLeg' is not a segment")},
                                    std::pair{channels, std::string("'left_shank' has CHANNELS 1 (Xrotation); figure 'human' gives it CHANNELS 3")},
                                    std::pair{offset, std::string("'left_shank' OFFSET")}}) {
    const InputError e = bvh_error(text);
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("edited.bvh: line ", 0), 0u) << msg;
    EXPECT_NE(msg.find(words), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    const int line = line_of(text, text == renamed ? "JOINT LeftLeg" : "JOINT left_shank");
    EXPECT_EQ(e.field(), "line " + std::to_string(line)) << msg;
  }
  // A MOTION row with a value missing: the line of that row.
  const auto motion = good.find("Frame Time:");
  const auto row2 = good.find('\n', good.find('\n', motion) + 1) + 1;  // second MOTION row
  std::string short_row = good;
  short_row.erase(short_row.find_last_of(' ', short_row.find('\n', row2)), short_row.find('\n', row2) - short_row.find_last_of(' ', short_row.find('\n', row2)));
  const InputError e = bvh_error(short_row);
  EXPECT_EQ(e.field(), "line " + std::to_string(line_of(good, "Frame Time:") + 2)) << e.what();
  EXPECT_NE(std::string(e.what()).find("frame 1 has"), std::string::npos) << e.what();
  // Fewer rows than Frames: says.
  std::string truncated = good.substr(0, row2);
  EXPECT_NE(std::string(bvh_error(truncated).what()).find("MOTION rows; 'Frames:' says 4"), std::string::npos);
  // Not a BVH at all.
  EXPECT_EQ(bvh_error("{\"format\": \"posture-trajectory\"}").field(), "line 1");
}

TEST(CsvImport, WrongColumnsAndBadNumbersNameLineAndColumn) {
  const Figure& fig = human();
  const std::string good = trajectory_csv(test::make_test_trajectory(fig, 3), fig);
  ASSERT_NO_THROW(trajectory_from_csv(good, fig, "good.csv"));
  // A column of another figure.
  const std::string third = fig.dof_names()[2];
  InputError e = csv_error(replace_once(good, "," + third + ",", ",tail_wag,"));
  EXPECT_EQ(e.field(), "line 1, column 5") << e.what();
  EXPECT_NE(std::string(e.what()).find("tail_wag"), std::string::npos);
  // A column missing.
  e = csv_error(replace_once(good, "," + third + ",", ","));
  EXPECT_EQ(e.field(), "line 1") << e.what();
  EXPECT_NE(std::string(e.what()).find("names 101 DOFs"), std::string::npos) << e.what();
  // A number that is not one, on the third line, in the fourth column (the second DOF).
  std::vector<std::string> lines;
  {
    std::stringstream ss(good);
    std::string l;
    while (std::getline(ss, l)) lines.push_back(l);
  }
  std::string row = lines[2];
  std::vector<std::string> cells;
  {
    std::stringstream ss(row);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
  }
  cells[3] = "1.2.3";
  std::string joined;
  for (std::size_t i = 0; i < cells.size(); ++i) joined += (i ? "," : "") + cells[i];
  e = csv_error(replace_once(good, row, joined));
  EXPECT_EQ(e.field(), "line 3, column 4") << e.what();
  EXPECT_NE(std::string(e.what()).find("'1.2.3' is not a number"), std::string::npos) << e.what();
  // A row with too few fields.
  e = csv_error(replace_once(good, row, cells[0] + "," + cells[1]));
  EXPECT_EQ(e.field(), "line 3") << e.what();
  // Time going back: the fourth line's t before the third's.
  const std::string row4 = lines[3];
  e = csv_error(replace_once(good, row4, "0.01" + row4.substr(row4.find(','))));
  EXPECT_EQ(e.field(), "line 4, column 1") << e.what();
  EXPECT_NE(std::string(e.what()).find("back in time"), std::string::npos) << e.what();
  EXPECT_EQ(csv_error("").field(), "line 1");
}
