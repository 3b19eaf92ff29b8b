// OpenMesh is confined to this file.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "posture/mesh_io.hpp"

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "posture/error.hpp"

namespace posture {

namespace {
// Double-precision points and normals (OpenMesh's default traits are single precision, which
// rounds vertices to ~1e-7 relative on load).
struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

using FloatKey = std::array<float, 3>;

// OpenMesh's text readers (OBJ, OFF, ASCII PLY and STL) parse coordinates as float whatever the
// mesh's traits. The coordinates as written, in double, keyed by their float rounding: OBJ "v"
// and STL "vertex" lines, and the first three numbers of every line of three or more numbers
// (OFF and PLY vertex lines). A key that two different doubles share is dropped (ambiguous).
// Empty for binary files.
std::map<FloatKey, std::array<double, 3>> text_coordinates(const std::string& path) {
  std::map<FloatKey, std::array<double, 3>> out;
  std::map<FloatKey, bool> ambiguous;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find('\0') != std::string::npos) return {};  // binary (STL, PLY)
    if (line.rfind("format binary", 0) == 0) return {};
    std::istringstream ls(line);
    std::string first;
    if (!(ls >> first)) continue;
    std::vector<std::string> tokens;
    if (first != "v" && first != "vertex") tokens.push_back(first);
    for (std::string t; ls >> t && tokens.size() < 3;) tokens.push_back(t);
    if (tokens.size() < 3) continue;
    std::array<double, 3> v{};
    bool numeric = true;
    for (int k = 0; k < 3 && numeric; ++k) {
      char* end = nullptr;
      v[std::size_t(k)] = std::strtod(tokens[std::size_t(k)].c_str(), &end);
      numeric = end && *end == '\0' && end != tokens[std::size_t(k)].c_str();
    }
    if (!numeric) continue;
    const FloatKey key{float(v[0]), float(v[1]), float(v[2])};
    auto [it, inserted] = out.emplace(key, v);
    if (!inserted && it->second != v) ambiguous[key] = true;
  }
  for (const auto& [key, amb] : ambiguous)
    if (amb) out.erase(key);
  return out;
}
}  // namespace

std::shared_ptr<const TriangleMesh> load_mesh(const std::string& path, double scale,
                                              const std::string& referring_file, const std::string& field) {
  const std::string where = referring_file.empty() ? path : referring_file;
  const std::string what = referring_file.empty() ? std::string() : field;
  if (!(scale > 0.0)) throw InputError(where, what.empty() ? "scale" : what, "mesh scale must be > 0");
  if (!std::filesystem::exists(path))
    throw InputError(where, what, "mesh file '" + path + "' does not exist; check the path (relative to the file that names it)");
  OMesh om;
  OpenMesh::IO::Options opt;
  if (!OpenMesh::IO::read_mesh(om, path, opt))
    throw InputError(where, what, "mesh file '" + path + "' could not be read; use OBJ, OFF, STL or PLY");
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->source = path;
  mesh->vertices.reserve(om.n_vertices());
  const auto exact = text_coordinates(path);
  for (auto v : om.vertices()) {
    auto p = om.point(v);
    const auto it = exact.find(FloatKey{float(p[0]), float(p[1]), float(p[2])});
    if (it != exact.end()) p = OpenMesh::Vec3d(it->second[0], it->second[1], it->second[2]);
    mesh->vertices.emplace_back(scale * p[0], scale * p[1], scale * p[2]);
  }
  for (auto f : om.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : om.fv_range(f)) {
      if (k < 3) t[k] = v.idx();
      ++k;
    }
    if (k == 3) mesh->triangles.push_back(t);
  }
  if (mesh->triangles.empty())
    throw InputError(where, what, "mesh file '" + path + "' has no faces; export it with triangles or polygons");
  return mesh;
}

}  // namespace posture
