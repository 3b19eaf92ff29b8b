// Meshes load in double precision: a vertex coordinate with ten significant digits survives
// loading from the text formats (OpenMesh's readers parse text as float; the loader re-reads the
// coordinates as written).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "posture/mesh_io.hpp"

using namespace posture;

namespace {

const double kX = 0.1234567891, kY = -2.718281828459, kZ = 1.000000123;

std::string write(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

void expect_exact_first_vertex(const std::string& path) {
  const auto mesh = load_mesh(path);
  ASSERT_EQ(mesh->triangles.size(), 1u) << path;
  const Eigen::Vector3d v(kX, kY, kZ);
  bool found = false;
  for (const auto& p : mesh->vertices) found = found || (p - v).cwiseAbs().maxCoeff() <= 1e-15;
  EXPECT_TRUE(found) << path << ": no vertex equals (" << kX << ", " << kY << ", " << kZ << ") to 1e-15";
  // Single precision would be off by ~1e-9 here: the test can tell the two apart.
  EXPECT_GT(std::abs(double(float(kX)) - kX), 1e-10);
}

}  // namespace

TEST(MeshIo, ObjVerticesKeepDoublePrecision) {
  expect_exact_first_vertex(write("posture_precision.obj", "v 0.1234567891 -2.718281828459 1.000000123\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
}

TEST(MeshIo, OffPlyAndAsciiStlVerticesKeepDoublePrecision) {
  expect_exact_first_vertex(write("posture_precision.stl",
                                  "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0.1234567891 -2.718281828459 1.000000123\n"
                                  "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"));
  expect_exact_first_vertex(write("posture_precision.off", "OFF\n3 1 0\n0.1234567891 -2.718281828459 1.000000123\n1 0 0\n0 1 0\n3 0 1 2\n"));
  expect_exact_first_vertex(write("posture_precision.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                                  "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                  "0.1234567891 -2.718281828459 1.000000123\n1 0 0\n0 1 0\n3 0 1 2\n"));
}

TEST(MeshIo, ScaleIsAppliedInDouble) {
  const auto mesh = load_mesh(write("posture_precision_scaled.obj", "v 0.1234567891 -2.718281828459 1.000000123\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), 0.001);
  EXPECT_NEAR(mesh->vertices[0].x(), 0.001 * kX, 1e-18);
}
