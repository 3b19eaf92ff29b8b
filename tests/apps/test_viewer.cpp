// The BVH as three.js's BVHLoader reads it (under node), the viewer page in headless Chromium,
// and snapshots. Skipped (with the reason) when node, the viewer bundle or Chromium is missing.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

#include "apps/bvh_reader.hpp"
#include "support/cli_run.hpp"
#include "apps/test_motion.hpp"
#include "posture/distance.hpp"
#include "posture/kinematics.hpp"
#include "posture/trajectory_io.hpp"

#ifndef POSTURE_VIEWER_DIR
#define POSTURE_VIEWER_DIR ""
#define POSTURE_VIEWER_JS ""
#define POSTURE_NODE ""
#endif

namespace fs = std::filesystem;
using namespace posture;
using nlohmann::json;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("posture-test-viewer-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool have_node() { return std::string(POSTURE_NODE).find('/') != std::string::npos && fs::exists(POSTURE_NODE); }
bool have_modules() { return fs::exists(fs::path(POSTURE_VIEWER_DIR) / "node_modules" / "three"); }
bool have_bundle() { return fs::exists(POSTURE_VIEWER_JS); }
bool have_chromium() { return fs::exists("/usr/bin/chromium"); }

std::string node_script(const std::string& name) {
  return test::quote(POSTURE_NODE) + " " + test::quote((fs::path(POSTURE_VIEWER_DIR) / "test" / name).string());
}

const Figure& human() {
  static const Figure f = load_figure(test::data_file("figures/human.json"));
  return f;
}

json quaternion_json(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return {q.x(), q.y(), q.z(), q.w()};
}

// A motion and a scene with a box around the right hand's last position (so it penetrates there).
struct Fixture {
  fs::path dir, motion, scene;
  int frames = 0, hand = -1;
};

// The closest pair of segments that may not touch (brute force over every shape pair: the oracle
// for the page's self pairs).
struct SelfContact {
  double d = std::numeric_limits<double>::infinity();
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
};
SelfContact closest_self_pair(const Eigen::VectorXd& q) {
  const Figure& fig = human();
  KinematicsData kd(fig);
  forward_kinematics(fig, kd, q);
  const WorldShapes ws = world_shapes(fig, kd);
  SelfContact best;
  for (std::size_t i = 0; i < ws.shapes.size(); ++i)
    for (std::size_t k = i + 1; k < ws.shapes.size(); ++k) {
      if (ws.segment[i] == ws.segment[k] || fig.contact_allowed(ws.segment[i], ws.segment[k])) continue;
      const DistanceResult r = distance(ws.shapes[i], ws.shapes[k]);
      if (r.distance < best.d) best = {r.distance, r.point_a, r.point_b};
    }
  return best;
}

// The right arm turned in and folded into the chest: the forearm deep in the lower thorax (two
// segments that may not touch).
Eigen::VectorXd arm_into_chest() {
  Eigen::VectorXd q = human().neutral();
  const double deg = std::numbers::pi / 180.0;
  q[human().dof_id("right_shoulder_abduct")] = -30 * deg;
  q[human().dof_id("right_shoulder_rotate")] = 90 * deg;
  q[human().dof_id("right_elbow_flex")] = 100 * deg;
  return q;
}

Fixture make_fixture(const std::string& name, int frames, int self_contact_frame = -1) {
  Fixture fx;
  fx.dir = temp_dir(name);
  fx.frames = frames;
  Trajectory tr = test::make_test_trajectory(human(), frames);
  if (self_contact_frame >= 0) tr.frames[self_contact_frame].q = arm_into_chest();
  tr.figure = test::data_file("figures/human.json");
  fx.motion = fx.dir / "motion.json";
  write_trajectory(tr, human(), fx.motion.string());
  KinematicsData kd(human());
  forward_kinematics(human(), kd, tr.frames.back().q);
  fx.hand = human().segment("right_hand");
  const Eigen::Vector3d c = kd.world[fx.hand].translation();
  json scene = {{"floor", 0.0},
                {"obstacles", json::array({{{"name", "box"}, {"type", "box"},
                                            {"center", {c.x(), c.y(), c.z()}}, {"size", {0.12, 0.12, 0.12}}}})}};
  fx.scene = fx.dir / "scene.json";
  std::ofstream(fx.scene) << scene.dump(1);
  return fx;
}

}  // namespace

TEST(BvhInThree, BvhLoaderReadsEveryJointAndFrame) {
  if (!have_node() || !have_modules()) GTEST_SKIP() << "node or viewer/node_modules missing (build posture_viewer)";
  const Figure& fig = human();
  const Trajectory tr = test::make_test_trajectory(fig, 20);
  const fs::path d = temp_dir("bvh");
  write_trajectory(tr, fig, (d / "m.bvh").string());
  // Expectations from forward kinematics, in the BVH's joint order (depth first, as the file lists them).
  const test::BvhFile bvh = test::read_bvh_file((d / "m.bvh").string());
  std::vector<int> order;
  json names = json::array();
  for (const auto& n : bvh.nodes)
    if (!n.end_site) {
      order.push_back(fig.segment(n.name));
      names.push_back(n.name);
    }
  ASSERT_EQ(static_cast<int>(order.size()), fig.segment_count());
  // A joint's BVH world rotation is M R_j(q) F_j, F_j the joint's frame (trajectory_io.hpp; checked
  // independently of F_j in test_trajectory_io).
  const Eigen::Matrix3d M = zup_to_yup();
  const auto layout = bvh_layout(fig);
  KinematicsData kd(fig);
  json positions = json::array(), rotations = json::array();
  for (const auto& f : tr.frames) {
    forward_kinematics(fig, kd, f.q);
    json p = json::array(), r = json::array();
    for (int j : order) {
      const Eigen::Vector3d x = M * kd.world[j].translation();
      p.push_back({x.x(), x.y(), x.z()});
      r.push_back(quaternion_json(M * kd.world[j].linear() * layout[j].frame));
    }
    positions.push_back(p);
    rotations.push_back(r);
  }
  std::ofstream(d / "expected.json") << json{{"joints", names}, {"frame_time", 1.0 / tr.fps},
                                             {"positions", positions}, {"rotations", rotations}}
                                            .dump();
  const auto r = test::run(node_script("bvh_check.mjs") + " " + test::quote((d / "m.bvh").string()) + " " +
                           test::quote((d / "expected.json").string()));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("bvh_check: ok " + std::to_string(fig.segment_count()) + " joints, 20 frames"), std::string::npos)
      << r.out << r.err;
}

TEST(ViewerPage, IsSelfContained) {
  if (!have_bundle()) GTEST_SKIP() << "viewer bundle not built (needs node/npm)";
  const Fixture fx = make_fixture("page", 10);
  const fs::path page = fx.dir / "page.html";
  const auto r = test::posture_cli("view " + test::quote(fx.motion.string()) + " --scene " +
                                   test::quote(fx.scene.string()) + " --out " + test::quote(page.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(page);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("id=\"posture-data\""), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("import("), std::string::npos) << "no dynamic imports";
  EXPECT_GT(html.size(), 300000u) << "three.js is bundled in";
  // The embedded document carries every frame and the obstacle.
  const auto a = html.find("id=\"posture-data\">") + 18;
  const json doc = json::parse(html.substr(a, html.find("</script>", a) - a));
  EXPECT_EQ(doc.at("frames").size(), 10u);
  EXPECT_EQ(doc.at("obstacles").size(), 1u);
  EXPECT_EQ(doc.at("segments").size(), static_cast<std::size_t>(human().segment_count()));
  // The box encloses the right hand's last position: the hand penetrates it there.
  const double hand_clearance = doc.at("frames").back().at("segment_clearance").at(fx.hand).get<double>();
  EXPECT_LT(hand_clearance, 0.0);
}

// Long work shows a progress bar on a terminal only: none when stderr is a pipe, none with --quiet.
TEST(ViewerPage, ProgressBarOnlyOnATerminal) {
  if (!have_bundle()) GTEST_SKIP() << "viewer bundle not built (needs node/npm)";
  const Fixture fx = make_fixture("progress", 6);
  const std::string args = "view " + test::quote(fx.motion.string()) + " --out " + test::quote((fx.dir / "p.html").string());
  const auto piped = test::posture_cli(args);
  ASSERT_EQ(piped.code, 0) << piped.err;
  EXPECT_EQ(piped.err, "");
  EXPECT_NE(piped.out.find("p.html"), std::string::npos) << "says where the page is";
  if (!fs::exists("/usr/bin/script")) GTEST_SKIP() << "no script(1) to make a terminal";
  const auto tty = test::run("/usr/bin/script -qec " + test::quote(test::quote(POSTURE_CLI) + " " + args) + " /dev/null");
  EXPECT_EQ(tty.code, 0);
  EXPECT_NE(tty.out.find("frames ["), std::string::npos) << tty.out;
  EXPECT_NE(tty.out.find("6/6"), std::string::npos) << tty.out;
  const auto quiet =
      test::run("/usr/bin/script -qec " + test::quote(test::quote(POSTURE_CLI) + " --quiet " + args) + " /dev/null");
  EXPECT_EQ(quiet.code, 0);
  EXPECT_EQ(quiet.out.find("frames ["), std::string::npos) << quiet.out;
}

// A reach's searched C-space cells become points at the hand for each cell, with their index.
TEST(ViewerPage, ReachCellsArePlacedByForwardKinematics) {
  if (!have_bundle()) GTEST_SKIP() << "viewer bundle not built (needs node/npm)";
  const Figure& fig = human();
  Trajectory tr = test::make_test_trajectory(fig, 2);
  tr.figure = test::data_file("figures/human.json");
  const std::vector<std::string> dofs = {"right_shoulder_flex", "right_elbow_flex"};
  json cells = json::array();
  for (int k = 0; k < 4; ++k) cells.push_back({{"values", {0.3 * k, 0.2 * k}}, {"index", 0.25 * k}});
  tr.extra["cells"] = {{"dofs", dofs}, {"segment", "right_forearm"}, {"cells", cells}};
  const fs::path d = temp_dir("cells");
  write_trajectory(tr, fig, (d / "reach.json").string());
  const auto r = test::posture_cli("--quiet view " + test::quote((d / "reach.json").string()) + " --out " +
                                   test::quote((d / "reach.html").string()));
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(d / "reach.html");
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto a = html.find("id=\"posture-data\">") + 18;
  const json doc = json::parse(html.substr(a, html.find("</script>", a) - a));
  const json& points = doc.at("cells").at("points");
  ASSERT_EQ(points.size(), 4u);
  KinematicsData kd(fig);
  const int forearm = fig.segment("right_forearm");
  for (int k = 0; k < 4; ++k) {
    Eigen::VectorXd q = tr.frames[0].q;
    q[fig.dof_id(dofs[0])] = 0.3 * k;
    q[fig.dof_id(dofs[1])] = 0.2 * k;
    forward_kinematics(fig, kd, q);
    // The forearm's far end (the wrist) is its frame origin moved along the shape's axis.
    const Eigen::Vector3d wrist = kd.world[fig.segment("right_hand")].translation();
    const Eigen::Vector3d p(points[k][0].get<double>(), points[k][1].get<double>(), points[k][2].get<double>());
    EXPECT_LT((p - wrist).norm(), 0.05) << "cell " << k;
    EXPECT_GT((p - kd.world[forearm].translation()).norm(), 0.2) << "not the elbow";
    EXPECT_DOUBLE_EQ(points[k][3].get<double>(), 0.25 * k);
  }
}

// The page's self pairs are the closest pairs of segments that may not touch, as an exact
// brute-force oracle finds them; a frame with the right forearm folded into the chest lists a penetrating pair first.
TEST(ViewerPage, SelfPairsAreTheClosestSegmentsThatMayNotTouch) {
  if (!have_bundle()) GTEST_SKIP() << "viewer bundle not built (needs node/npm)";
  const int crossed = 3;
  const Fixture fx = make_fixture("self", 8, crossed);
  const fs::path page = fx.dir / "page.html";
  const auto r = test::posture_cli("--quiet view " + test::quote(fx.motion.string()) + " --out " + test::quote(page.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(page);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto a = html.find("id=\"posture-data\">") + 18;
  const json doc = json::parse(html.substr(a, html.find("</script>", a) - a));
  const Trajectory tr = read_trajectory(fx.motion.string());
  int with_pairs = 0;
  for (int f = 0; f < fx.frames; ++f) {
    const SelfContact oracle = closest_self_pair(tr.frames[f].q);
    const json& self = doc.at("frames")[f].at("self_witness");
    if (oracle.d > 0.05) {
      EXPECT_TRUE(self.empty()) << "frame " << f << ": nothing within 5 cm, yet " << self.dump();
      continue;
    }
    ++with_pairs;
    ASSERT_FALSE(self.empty()) << "frame " << f << ": the oracle finds a pair " << oracle.d << " m apart";
    EXPECT_NEAR(self[0][6].get<double>(), oracle.d, 2e-6) << "frame " << f;
    for (std::size_t k = 1; k < self.size(); ++k) EXPECT_GE(self[k][6].get<double>(), self[k - 1][6].get<double>());
    const int sa = self[0][7].get<int>(), sb = self[0][8].get<int>();
    EXPECT_FALSE(human().contact_allowed(sa, sb)) << human().segments[sa].name << " " << human().segments[sb].name;
  }
  const SelfContact legs = closest_self_pair(arm_into_chest());
  ASSERT_LT(legs.d, -0.05) << "the forearm is deep in the chest";
  const json& first = doc.at("frames")[crossed].at("self_witness")[0];
  EXPECT_NEAR(first[6].get<double>(), legs.d, 2e-6);
  const std::set<std::string> pair = {human().segments[first[7].get<int>()].name, human().segments[first[8].get<int>()].name};
  EXPECT_EQ(pair, (std::set<std::string>{"right_forearm", "thorax_lower"}));
  EXPECT_GE(with_pairs, 1);
}

TEST(ViewerPage, WorksInHeadlessChromium) {
  if (!have_bundle() || !have_node() || !have_modules() || !have_chromium())
    GTEST_SKIP() << "needs node, the viewer bundle and /usr/bin/chromium";
  const int crossed = 5;
  const Fixture fx = make_fixture("chromium", 12, crossed);
  const SelfContact legs = closest_self_pair(arm_into_chest());
  ASSERT_LT(legs.d, -0.05) << "the forearm is deep in the chest";
  int clear_frame = -1;
  {
    const Trajectory tr = read_trajectory(fx.motion.string());
    for (int f = 0; f < fx.frames && clear_frame < 0; ++f)
      if (closest_self_pair(tr.frames[f].q).d > 0.0) clear_frame = f;
  }
  const fs::path page = fx.dir / "page.html";
  auto r = test::posture_cli("view " + test::quote(fx.motion.string()) + " --scene " + test::quote(fx.scene.string()) +
                             " --out " + test::quote(page.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  int shapes = 0;
  for (const auto& s : human().segments) shapes += static_cast<int>(s.shapes.size());
  std::ofstream(fx.dir / "expect.json") << json{{"segments", human().segment_count()}, {"figure_meshes", shapes},
                                                {"obstacles", 1}, {"frames", fx.frames},
                                                {"red_segment", fx.hand}, {"red_frame", fx.frames - 1},
                                                {"self_frame", crossed},
                                                {"self_points", {{legs.a.x(), legs.a.y(), legs.a.z()},
                                                                 {legs.b.x(), legs.b.y(), legs.b.z()}}}};
  if (clear_frame >= 0) {
    json e = json::parse(std::ifstream(fx.dir / "expect.json"));
    e["clear_frame"] = clear_frame;
    std::ofstream(fx.dir / "expect.json") << e.dump();
  }
  r = test::run(node_script("viewer_check.mjs") + " " + test::quote(page.string()) + " " +
                test::quote((fx.dir / "expect.json").string()) + " " + test::quote((fx.dir / "shots").string()));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("viewer_check: ok"), std::string::npos) << r.out << r.err;
}

TEST(Snapshot, WritesDifferentPngsOfChosenFrames) {
  if (!have_bundle() || !have_chromium()) GTEST_SKIP() << "needs the viewer bundle and /usr/bin/chromium";
  const Fixture fx = make_fixture("snapshot", 9);
  const fs::path out = fx.dir / "pictures";
  const auto r = test::posture_cli("snapshot " + test::quote(fx.motion.string()) + " --scene " +
                                   test::quote(fx.scene.string()) + " --frames 0,mid,last --size 480x360 --out " +
                                   test::quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "") << "no progress bar when stderr is not a terminal";
  EXPECT_NE(r.out.find("motion-frame0008.png"), std::string::npos) << "lists what it wrote";
  std::vector<std::string> pngs;
  for (const char* name : {"motion-frame0000.png", "motion-frame0004.png", "motion-frame0008.png"}) {
    const fs::path p = out / name;
    ASSERT_TRUE(fs::exists(p)) << p;
    std::ifstream in(p, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(bytes.substr(1, 3), "PNG");
    // Width and height from the IHDR chunk.
    auto be32 = [&](std::size_t at) {
      return (static_cast<unsigned char>(bytes[at]) << 24) | (static_cast<unsigned char>(bytes[at + 1]) << 16) |
             (static_cast<unsigned char>(bytes[at + 2]) << 8) | static_cast<unsigned char>(bytes[at + 3]);
    };
    EXPECT_EQ(be32(16), 480);
    EXPECT_EQ(be32(20), 360);
    pngs.push_back(bytes);
  }
  EXPECT_NE(pngs.front(), pngs.back());
}

TEST(Snapshot, BadFramesAreOneLineErrors) {
  const Fixture fx = make_fixture("snapshot_bad", 4);
  for (const char* frames : {"0,7", "middle", ""}) {
    const auto r = test::posture_cli("snapshot " + test::quote(fx.motion.string()) + " --frames '" + frames +
                                     "' --out " + test::quote((fx.dir / "p").string()));
    EXPECT_EQ(r.code, 2) << frames;
    EXPECT_EQ(r.err.rfind("posture: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("--frames"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(fx.dir / "p" / "motion-frame0000.png"));
  }
}
