// Trajectory files: the JSON round trip is lossless, bad files give one InputError naming file and
// field, CSV holds every DOF, and the BVH reproduces the figure's forward kinematics.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "apps/bvh_reader.hpp"
#include "apps/test_motion.hpp"
#include "posture/bvh_import.hpp"
#include "posture/csv_import.hpp"
#include "posture/error.hpp"
#include "posture/kinematics.hpp"
#include "posture/trajectory_io.hpp"

namespace fs = std::filesystem;
using namespace posture;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("posture-test-exports-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}


const Figure& human() {
  static const Figure f = load_figure(test::data_file("figures/human.json"));
  return f;
}

// Writes `text` as a trajectory file and returns the InputError reading it gives.
InputError read_error(const std::string& text) {
  const fs::path p = temp_dir("bad") / "bad.json";
  std::ofstream(p) << text;
  try {
    read_trajectory(p.string());
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for " << text;
  return InputError("", "", "");
}

std::string good_json() {
  return R"({"format": "posture-trajectory", "version": 1, "fps": 30, "dofs": ["a", "b"],
             "frames": [{"t": 0, "q": [0.1, 0.2]}, {"t": 0.5, "q": [0.3, 0.4]}]})";
}

}  // namespace

TEST(TrajectoryJson, RoundTripIsLossless) {
  Trajectory tr = test::make_test_trajectory(human(), 12);
  tr.scene = "scenes/low_beam.json";
  tr.goal_reached = false;
  tr.note = "stuck under the beam";
  tr.frames[3].escape = "random_walk";
  tr.frames[4].contacts = {"left_foot", "seat"};
  tr.frames[5].balanced = false;
  tr.frames[6].clearance = std::numeric_limits<double>::quiet_NaN();
  tr.frames[7].potential = 1.0 / 3.0;
  tr.extra["cells"] = nlohmann::json::array({{{"values", {0.1, 0.2}}, {"index", 0.5}}});
  const fs::path p = temp_dir("json") / "motion.json";
  write_trajectory(tr, human(), p.string());
  const Trajectory back = read_trajectory(p.string());

  EXPECT_EQ(back.figure, tr.figure);
  EXPECT_EQ(back.scene, tr.scene);
  EXPECT_EQ(back.dof_names, tr.dof_names);
  EXPECT_EQ(back.fps, tr.fps);
  EXPECT_EQ(back.goal_reached, false);
  EXPECT_EQ(back.note, tr.note);
  EXPECT_EQ(back.extra, tr.extra);
  ASSERT_EQ(back.frames.size(), tr.frames.size());
  for (std::size_t i = 0; i < tr.frames.size(); ++i) {
    const auto &a = tr.frames[i], &b = back.frames[i];
    EXPECT_EQ(a.t, b.t);
    ASSERT_EQ(a.q.size(), b.q.size());
    for (Eigen::Index k = 0; k < a.q.size(); ++k) EXPECT_EQ(a.q[k], b.q[k]) << "frame " << i << " dof " << k;  // bit-exact
    EXPECT_EQ(a.arc, b.arc);
    EXPECT_EQ(a.motions, b.motions);
    EXPECT_EQ(a.contacts, b.contacts);
    EXPECT_EQ(a.balanced, b.balanced);
    EXPECT_EQ(a.com, b.com);
    if (std::isnan(a.clearance)) EXPECT_TRUE(std::isnan(b.clearance));
    else EXPECT_EQ(a.clearance, b.clearance);
    EXPECT_EQ(a.potential, b.potential);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.escape, b.escape);
    EXPECT_EQ(a.closest_pair, b.closest_pair);
  }
}

TEST(TrajectoryJson, GoodMinimalFileReads) {
  const fs::path p = temp_dir("good") / "m.json";
  std::ofstream(p) << good_json();
  const Trajectory tr = read_trajectory(p.string());
  ASSERT_EQ(tr.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(tr.frames[1].q[1], 0.4);
  EXPECT_TRUE(std::isnan(tr.frames[0].clearance));
}

TEST(TrajectoryJson, BadFilesNameFileAndField) {
  struct Case {
    std::string from, to, field, words;
  };
  const std::vector<Case> cases = {
      {"posture-trajectory", "posture-figure", "format", "expected 'posture-trajectory'"},
      {"\"version\": 1", "\"version\": 7", "version", "reads version 1"},
      {"[0.3, 0.4]", "[0.3]", "frames[1].q", "has 1 values"},
      {"[0.3, 0.4]", "[0.3, \"x\"]", "frames[1].q", ""},
      {"\"t\": 0.5", "\"t\": -1", "frames[1].t", ""},
      {"\"fps\": 30", "\"fps\": 0", "fps", ""},
      {"[\"a\", \"b\"]", "[\"a\", \"a\"]", "dofs[1]", "appears twice"},
      {"{\"t\": 0, \"q\": [0.1, 0.2]}, ", "", "", ""},  // still valid: one frame
  };
  for (const auto& c : cases) {
    std::string text = good_json();
    const auto at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    if (c.field.empty()) continue;
    const InputError e = read_error(text);
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    EXPECT_NE(e.field().find(c.field), std::string::npos) << "field '" << e.field() << "' for " << c.to;
    EXPECT_NE(std::string(e.what()).find(c.words), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
  }
  // Times going back, a missing field, an empty frame list, not JSON at all.
  std::string back = good_json();
  back.replace(back.find("\"t\": 0.5"), 8, "\"t\": 0.0");
  back.replace(back.find("\"t\": 0,"), 7, "\"t\": 0.2,");
  EXPECT_NE(std::string(read_error(back).what()).find("time order"), std::string::npos);
  std::string missing = good_json();
  missing.replace(missing.find("\"dofs\""), 6, "\"dofz\"");
  EXPECT_EQ(read_error(missing).field(), "dofs");
  EXPECT_NE(std::string(read_error(R"({"format": "posture-trajectory", "version": 1, "dofs": [], "frames": []})").what())
                .find("at least one frame"),
            std::string::npos);
  EXPECT_NE(std::string(read_error("{not json").what()).find("bad.json"), std::string::npos);
}

TEST(TrajectoryFiles, UnknownExtensionAndMissingDirectoryWriteNothing) {
  const Trajectory tr = test::make_test_trajectory(human(), 3);
  const fs::path d = temp_dir("ext");
  EXPECT_THROW(write_trajectory(tr, human(), (d / "m.txt").string()), InputError);
  EXPECT_THROW(write_trajectory(tr, human(), (d / "no" / "such" / "m.bvh").string()), InputError);
  EXPECT_TRUE(fs::is_empty(d));
}

TEST(TrajectoryFiles, WrongFigureIsRejectedForBvhAndCsv) {
  Trajectory tr = test::make_test_trajectory(human(), 3);
  tr.dof_names[7] = "tail_wag";
  const fs::path d = temp_dir("wrongfig");
  for (const char* name : {"m.bvh", "m.csv"}) {
    try {
      write_trajectory(tr, human(), (d / name).string());
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "dofs");
      EXPECT_NE(std::string(e.what()).find("tail_wag"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(fs::is_empty(d));
}

TEST(TrajectoryCsv, OneRowPerFrameOneColumnPerDof) {
  const Trajectory tr = test::make_test_trajectory(human(), 9);
  const fs::path p = temp_dir("csv") / "m.csv";
  write_trajectory(tr, human(), p.string());
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) header.push_back(cell);
  }
  ASSERT_EQ(header.size(), tr.dof_names.size() + 2);
  EXPECT_EQ(header[0], "t");
  EXPECT_EQ(header[1], "arc");
  for (std::size_t i = 0; i < tr.dof_names.size(); ++i) EXPECT_EQ(header[i + 2], tr.dof_names[i]);
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    ASSERT_EQ(cells.size(), header.size());
    const auto& f = tr.frames.at(rows);
    EXPECT_EQ(std::stod(cells[0]), f.t);
    EXPECT_EQ(cells[1], f.arc);
    for (Eigen::Index k = 0; k < f.q.size(); ++k) EXPECT_EQ(std::stod(cells[k + 2]), f.q[k]);  // 17 digits: exact
    ++rows;
  }
  EXPECT_EQ(rows, tr.frames.size());
}

// The exported BVH, read by an independent parser, puts every joint where forward kinematics
// puts the segment (mapped to Y up), with the segment's rotation relative to its rest pose.
TEST(TrajectoryBvh, ReproducesForwardKinematics) {
  const Figure& fig = human();
  const Trajectory tr = test::make_test_trajectory(fig, 15);
  const fs::path p = temp_dir("bvh") / "m.bvh";
  write_trajectory(tr, fig, p.string());
  const test::BvhFile bvh = test::read_bvh_file(p.string());
  EXPECT_EQ(bvh.joint_count(), fig.segment_count());
  EXPECT_EQ(bvh.frame_count, static_cast<int>(tr.frames.size()));
  EXPECT_NEAR(bvh.frame_time, 1.0 / tr.fps, 1e-9);

  const Eigen::Matrix3d M = zup_to_yup();
  const auto layout = bvh_layout(fig);
  KinematicsData kd(fig), kd0(fig);
  forward_kinematics(fig, kd0, tr.frames[0].q);
  const auto world0 = bvh.world(0);
  double worst_p = 0, worst_r = 0, worst_rel = 0;
  for (int f = 0; f < bvh.frame_count; ++f) {
    forward_kinematics(fig, kd, tr.frames[f].q);
    const auto world = bvh.world(f);
    for (int j = 0; j < fig.segment_count(); ++j) {
      const int node = bvh.find(fig.segments[j].name);
      ASSERT_GE(node, 0) << fig.segments[j].name;
      const Eigen::Vector3d expect_p = M * kd.world[j].translation();
      const Eigen::Matrix3d expect_R = M * kd.world[j].linear() * layout[j].frame;
      worst_p = std::max(worst_p, (world[node].translation() - expect_p).norm());
      worst_r = std::max(worst_r, (world[node].linear() - expect_R).norm());
      // Independent of the layout's frames: the rotation from frame 0 to frame f is the segment's.
      const Eigen::Matrix3d rel_bvh = world[node].linear() * world0[node].linear().transpose();
      const Eigen::Matrix3d rel_fk = M * kd.world[j].linear() * kd0.world[j].linear().transpose() * M.transpose();
      worst_rel = std::max(worst_rel, (rel_bvh - rel_fk).norm());
    }
  }
  EXPECT_LT(worst_p, 1e-6) << "joint position error, m";
  EXPECT_LT(worst_r, 1e-6) << "joint rotation error";
  EXPECT_LT(worst_rel, 1e-6) << "joint rotation (relative to frame 0) error";
}

// Every joint whose frame is rest-aligned has the BVH world's axes at rest: the frame is then
// (M R_rest)^T. Only joints below an oblique joint have other frames, and those are axis permutations
// of their segment frames.
TEST(TrajectoryBvh, JointFramesAreRestAlignedOrAxisPermutations) {
  const Figure& fig = human();
  const auto layout = bvh_layout(fig);
  KinematicsData rest(fig);
  forward_kinematics(fig, rest, Eigen::VectorXd::Zero(fig.dof_count()));
  int aligned = 0;
  for (int j = 0; j < fig.segment_count(); ++j) {
    const Eigen::Matrix3d F = layout[j].frame;
    EXPECT_LT((F.transpose() * F - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(F.determinant(), 1.0, 1e-12);
    if ((F - (zup_to_yup() * rest.world[j].linear()).transpose()).norm() < 1e-9) {
      ++aligned;
    } else {
      EXPECT_NE(fig.segments[j].name.find("thumb"), std::string::npos) << fig.segments[j].name;
    }
  }
  EXPECT_EQ(aligned, fig.segment_count() - 6) << "all but the six thumb segments are rest-aligned";
}

// Y up: the standing figure's head is above its pelvis along BVH +Y; the figure's forward is BVH +Z.
TEST(TrajectoryBvh, StandingFigureIsYUpFacingZ) {
  const Figure& fig = human();
  Trajectory tr;
  tr.dof_names = fig.dof_names();
  tr.frames.push_back({});
  tr.frames[0].q = fig.neutral();
  const test::BvhFile bvh = test::read_bvh_text(trajectory_bvh(tr, fig));
  const auto w = bvh.world(0);
  const Eigen::Vector3d head = w[bvh.find("head")].translation(), pelvis = w[bvh.find("pelvis")].translation();
  EXPECT_GT(head.y() - pelvis.y(), 0.5);
  EXPECT_NEAR(head.x() - pelvis.x(), 0.0, 0.05);
  EXPECT_GT(pelvis.y(), 0.8);
  // Turning the figure to face the world's +Y (yaw 90 degrees) moves its forward (BVH +Z) to BVH +X.
  tr.frames[0].q[3] = std::numbers::pi / 2;
  tr.frames[0].q[0] = 0.0;
  const test::BvhFile turned = test::read_bvh_text(trajectory_bvh(tr, fig));
  const Eigen::Matrix3d R = turned.world(0)[turned.find("pelvis")].linear();
  EXPECT_LT((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 1e-9);
}

// Round trip JSON -> BVH -> values: every channel that carries one DOF gives back that DOF.
TEST(TrajectoryBvh, ChannelValuesGiveBackTheDofs) {
  const Figure& fig = human();
  const Trajectory tr = test::make_test_trajectory(fig, 10);
  const fs::path d = temp_dir("bvh_rt");
  write_trajectory(tr, fig, (d / "m.json").string());
  const Trajectory from_json = read_trajectory((d / "m.json").string());
  write_trajectory(from_json, fig, (d / "m.bvh").string());
  const test::BvhFile bvh = test::read_bvh_file((d / "m.bvh").string());
  const auto layout = bvh_layout(fig);
  int single = 0, euler = 0;
  for (const auto& b : layout) {
    const int node = bvh.find(b.name);
    ASSERT_GE(node, 0);
    EXPECT_EQ(bvh.nodes[node].channels, b.channels);
    euler += b.euler ? 1 : 0;
    // Blender's importer needs exactly three rotation channels per joint, about distinct axes.
    std::set<std::string> rotations;
    for (const auto& c : b.channels)
      if (c.ends_with("rotation")) rotations.insert(c);
    EXPECT_EQ(rotations.size(), 3u) << b.name;
    for (std::size_t c = 0; c < b.channels.size(); ++c) {
      if (!b.euler && b.dof[c] < 0 && b.channels[c].ends_with("rotation")) {  // an axis it cannot turn about
        for (int f = 0; f < bvh.frame_count; ++f) EXPECT_EQ(bvh.rows[f][bvh.nodes[node].first_channel + c], 0.0);
      }
      if (b.dof[c] < 0) continue;
      ++single;
      for (int f = 0; f < bvh.frame_count; ++f) {
        const double value = bvh.rows[f][bvh.nodes[node].first_channel + c];
        EXPECT_NEAR(b.sign[c] * value * std::numbers::pi / 180.0, tr.frames[f].q[b.dof[c]], 1e-9)
            << b.name << " " << b.channels[c];
      }
    }
  }
  // The shipped figure's DOF axes are BVH axes of their parent's BVH frame except the first thumb
  // joints' (turned 35 degrees in the hand): those two joints are written as Euler angles, every
  // other rotation DOF (all but the root's 3 sliding ones and the 2 x 2 of the first thumb joints)
  // has its own channel.
  EXPECT_EQ(single, fig.dof_count() - 3 - 4);
  EXPECT_EQ(euler, 2) << "the first thumb joints";
  for (const auto& b : layout) {
    if (b.euler) {
      EXPECT_NE(b.name.find("thumb_1"), std::string::npos) << b.name;
    }
  }
  // Root position channels carry the root's world position (Y up).
  const int root = bvh.find(fig.segments[0].name);
  KinematicsData kd(fig);
  forward_kinematics(fig, kd, tr.frames[4].q);
  const Eigen::Vector3d p = zup_to_yup() * kd.world[0].translation();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(bvh.rows[4][bvh.nodes[root].first_channel + k], p[k], 1e-9);
}

// A joint whose axes are oblique at rest is exported as exact Euler angles.
TEST(TrajectoryBvh, ObliqueAxesAreExactThroughEulerChannels) {
  Figure fig;
  fig.name = "arm";
  Segment root;
  root.name = "base";
  root.joint.type = Joint::Type::Free;
  const char* names[6] = {"root_x", "root_y", "root_z", "root_yaw", "root_roll", "root_pitch"};
  const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                   Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
  for (int k = 0; k < 6; ++k) {
    Dof d;
    d.name = names[k];
    d.type = k < 3 ? Dof::Type::Prismatic : Dof::Type::Revolute;
    d.axis = axes[k];
    d.min = -10;
    d.max = 10;
    root.joint.dofs.push_back(d);
  }
  root.mass = 1;
  root.shapes.push_back({Capsule{0.05, 0.3}, make_pose({0, 0, 0.15})});
  root.shape_names.push_back("");
  Segment link;
  link.name = "link";
  link.parent = 0;
  link.origin = make_pose({0, 0, 0.3}, {0.3, -0.4, 0.5});
  for (int k = 0; k < 2; ++k) {
    Dof d;
    d.name = k == 0 ? "bend" : "twist";
    d.axis = k == 0 ? Eigen::Vector3d(1, 1, 0).normalized() : Eigen::Vector3d::UnitZ();
    d.min = -3;
    d.max = 3;
    link.joint.dofs.push_back(d);
  }
  link.mass = 1;
  link.shapes.push_back({Capsule{0.04, 0.25}, make_pose({0, 0, 0.125})});
  link.shape_names.push_back("");
  fig.segments = {root, link};
  fig.finalize();

  const auto layout = bvh_layout(fig);
  ASSERT_EQ(layout.size(), 2u);
  EXPECT_TRUE(layout[1].euler);
  EXPECT_TRUE(layout[1].end_site);
  Trajectory tr;
  tr.dof_names = fig.dof_names();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (int f = 0; f < 40; ++f) {
    TrajectoryFrame fr;
    fr.t = f / 30.0;
    fr.q = Eigen::VectorXd(fig.dof_count());
    for (int k = 0; k < fig.dof_count(); ++k) fr.q[k] = u(rng);
    tr.frames.push_back(fr);
  }
  const std::string text = trajectory_bvh(tr, fig);
  const test::BvhFile bvh = test::read_bvh_text(text);
  const Eigen::Matrix3d M = zup_to_yup();
  KinematicsData kd0(fig), kd(fig);
  forward_kinematics(fig, kd0, tr.frames[0].q);
  const auto w0 = bvh.world(0);
  for (int f = 0; f < 40; ++f) {
    forward_kinematics(fig, kd, tr.frames[f].q);
    const auto w = bvh.world(f);
    for (int j = 0; j < 2; ++j) {
      EXPECT_LT((w[j].translation() - M * kd.world[j].translation()).norm(), 1e-6);
      EXPECT_LT((w[j].linear() * w0[j].linear().transpose() -
                 M * kd.world[j].linear() * kd0.world[j].linear().transpose() * M.transpose())
                    .norm(),
                1e-6);
    }
  }
  // Read back: the oblique, non-orthogonal pair of axes is solved exactly for both DOFs.
  const Trajectory back = trajectory_from_bvh(text, fig, "arm.bvh");
  ASSERT_EQ(back.frames.size(), tr.frames.size());
  for (int f = 0; f < 40; ++f)
    for (int k = 0; k < fig.dof_count(); ++k)
      EXPECT_NEAR(back.frames[f].q[k], tr.frames[f].q[k], 1e-8) << "frame " << f << " " << fig.dof_names()[k];
}
