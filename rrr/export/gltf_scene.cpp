// rrr/export/gltf_scene: see gltf_scene.h.
#include "rrr/export/gltf_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/ply.h"

namespace rrr {
namespace fs = std::filesystem;

namespace {

constexpr int kFloat = 5126, kUnsignedByte = 5121, kArrayBuffer = 34962;
constexpr int kPoints = 0, kLines = 1, kLineStrip = 3;

// Vertices of one primitive: float32 positions and RGBA8 colours.
struct Vertices {
  std::vector<float> positions;
  std::vector<uint8_t> colors;
  void Add(const Eigen::Vector3d& p, const std::array<uint8_t, 3>& c) {
    positions.insert(positions.end(),
                     {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
    colors.insert(colors.end(), {c[0], c[1], c[2], 255});
  }
  size_t size() const { return positions.size() / 3; }
};

struct GlbBuilder {
  std::string bin;
  nlohmann::json views = nlohmann::json::array(), accessors = nlohmann::json::array(), meshes = nlohmann::json::array();

  int View(const void* data, size_t bytes) {
    while (bin.size() % 4 != 0) bin.push_back('\0');
    views.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}, {"target", kArrayBuffer}});
    bin.append(static_cast<const char*>(data), bytes);
    return static_cast<int>(views.size()) - 1;
  }

  // A mesh of one primitive; returns the mesh index.
  int Mesh(const std::string& name, const Vertices& v, int mode) {
    RRR_CHECK(v.size() > 0) << "an empty glTF primitive";
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (size_t i = 0; i < v.positions.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], v.positions[i]);
      hi[i % 3] = std::max(hi[i % 3], v.positions[i]);
    }
    const int positions = View(v.positions.data(), v.positions.size() * sizeof(float));
    accessors.push_back({{"bufferView", positions},
                         {"componentType", kFloat},
                         {"count", v.size()},
                         {"type", "VEC3"},
                         {"min", {lo[0], lo[1], lo[2]}},
                         {"max", {hi[0], hi[1], hi[2]}}});
    const int colors = View(v.colors.data(), v.colors.size());
    accessors.push_back({{"bufferView", colors},
                         {"componentType", kUnsignedByte},
                         {"normalized", true},
                         {"count", v.size()},
                         {"type", "VEC4"}});
    const int n = static_cast<int>(accessors.size());
    meshes.push_back(
        {{"name", name},
         {"primitives",
          {{{"attributes", {{"POSITION", n - 2}, {"COLOR_0", n - 1}}}, {"mode", mode}, {"material", 0}}}}});
    return static_cast<int>(meshes.size()) - 1;
  }
};

}  // namespace

void GltfSceneOptions::Visit(OptionVisitor& v) {
  v.Field("max_points", max_points, "points.ply subsampled evenly to at most this many points");
  v.Field("max_frustums", max_frustums, "at most this many camera frustums (every k-th camera beyond)");
  v.Field("frustum_size", frustum_size, "frustum depth as a fraction of the scene's extent");
}

void GltfSceneOptions::Check(const std::string& prefix) const {
  RequireOption(max_points >= 0, prefix + "max_points", "must not be negative", "an integer >= 0");
  RequireOption(max_frustums >= 0, prefix + "max_frustums", "must not be negative", "an integer >= 0");
  RequireOption(frustum_size > 0.0 && std::isfinite(frustum_size), prefix + "frustum_size", "must be positive",
                "a fraction of the scene, e.g. 0.03");
}

GltfSceneSummary ExportGltfScene(const OutputFolder& folder, const std::string& path, const GltfSceneOptions& options) {
  options.Check();
  GltfSceneSummary summary;
  // Cameras (poses, intrinsics, image size).
  std::vector<OutputFrame> frames;
  for (int64_t i = 0; i < folder.size(); ++i) {
    OutputFrame f = folder.Read(i, false, false);
    std::tie(f.width, f.height) = folder.ImageSize(i);
    if (f.width == 0) {  // neither image nor depth: the predicted principal point is the image centre
      f.width = static_cast<int>(std::lround(2.0 * f.intrinsics.cx));
      f.height = static_cast<int>(std::lround(2.0 * f.intrinsics.cy));
    }
    frames.push_back(std::move(f));
  }
  const std::set<int64_t> keyframes = ReadRunEvents(folder.dir()).keyframes;

  PointCloud cloud;
  const fs::path ply = fs::path(folder.dir()) / "points.ply";
  if (fs::exists(ply)) cloud = ReadPly(ply.string());
  // Scene size: the camera path's extent, or the points' when the cameras barely move.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const OutputFrame& f : frames) {
    lo = lo.cwiseMin(f.world_from_cam.translation());
    hi = hi.cwiseMax(f.world_from_cam.translation());
  }
  double extent = (hi - lo).maxCoeff();
  if (!cloud.points.empty()) {
    Eigen::Vector3d plo = Eigen::Vector3d::Constant(1e300), phi = -plo;
    for (const Eigen::Vector3d& p : cloud.points) {
      plo = plo.cwiseMin(p);
      phi = phi.cwiseMax(p);
    }
    extent = std::max(extent, 0.25 * (phi - plo).maxCoeff());
  }
  if (!(extent > 0.0)) extent = 1.0;
  const double frustum_depth = options.frustum_size * extent;

  GlbBuilder glb;
  nlohmann::json children = nlohmann::json::array();
  nlohmann::json nodes = nlohmann::json::array();
  auto add_node = [&](const std::string& name, int mesh) {
    nodes.push_back({{"name", name}, {"mesh", mesh}});
    children.push_back(static_cast<int>(nodes.size()) - 1);
  };
  if (!cloud.points.empty() && options.max_points > 0) {
    Vertices points;
    const size_t n = cloud.points.size();
    const size_t keep = std::min<size_t>(n, static_cast<size_t>(options.max_points));
    for (size_t k = 0; k < keep; ++k) {
      const size_t i = keep == n ? k : static_cast<size_t>((static_cast<double>(k) * n) / keep);
      points.Add(cloud.points[i], cloud.colors.empty() ? std::array<uint8_t, 3>{200, 200, 200} : cloud.colors[i]);
    }
    add_node("points", glb.Mesh("points", points, kPoints));
    summary.points = static_cast<int64_t>(keep);
  }
  if (!frames.empty() && options.max_frustums > 0) {
    Vertices lines;
    const size_t every =
        (frames.size() + static_cast<size_t>(options.max_frustums) - 1) / static_cast<size_t>(options.max_frustums);
    for (size_t i = 0; i < frames.size(); i += every) {
      const OutputFrame& f = frames[i];
      const std::array<uint8_t, 3> colour = keyframes.count(static_cast<int64_t>(i))
                                                ? std::array<uint8_t, 3>{40, 170, 40}
                                                : std::array<uint8_t, 3>{30, 90, 200};
      const Eigen::Vector3d apex = f.world_from_cam.translation();
      Eigen::Vector3d corner[4];
      const double us[4] = {0, static_cast<double>(f.width), static_cast<double>(f.width), 0};
      const double vs[4] = {0, 0, static_cast<double>(f.height), static_cast<double>(f.height)};
      for (int c = 0; c < 4; ++c) corner[c] = f.world_from_cam * (frustum_depth * f.intrinsics.Ray(us[c], vs[c]));
      for (int c = 0; c < 4; ++c) {
        lines.Add(apex, colour);
        lines.Add(corner[c], colour);
        lines.Add(corner[c], colour);
        lines.Add(corner[(c + 1) % 4], colour);
      }
      ++summary.frustums;
    }
    add_node("cameras", glb.Mesh("cameras", lines, kLines));
    if (frames.size() >= 2) {
      Vertices path_vertices;
      for (const OutputFrame& f : frames) path_vertices.Add(f.world_from_cam.translation(), {240, 140, 20});
      add_node("trajectory", glb.Mesh("trajectory", path_vertices, kLineStrip));
    }
  }
  if (children.empty()) throw InputError(folder.dir(), "", "has nothing to draw", "cameras or points.ply");
  // The root: OpenCV world (y down, z forward) -> glTF (y up): 180 degrees about x.
  nodes.push_back({{"name", "rrr reconstruction (OpenCV world turned to glTF's y up)"},
                   {"rotation", {1.0, 0.0, 0.0, 0.0}},
                   {"children", children}});
  const int root = static_cast<int>(nodes.size()) - 1;
  nlohmann::json gltf = {
      {"asset", {{"version", "2.0"}, {"generator", "rrr (rrr/export/gltf_scene)"}}},
      {"extensionsUsed", {"KHR_materials_unlit"}},
      {"scene", 0},
      {"scenes", {{{"name", "reconstruction"}, {"nodes", {root}}}}},
      {"nodes", nodes},
      {"meshes", glb.meshes},
      {"materials",
       {{{"name", "vertex colours, unlit"},
         {"pbrMetallicRoughness",
          {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
         {"extensions", {{"KHR_materials_unlit", nlohmann::json::object()}}}}}},
      {"accessors", glb.accessors},
      {"bufferViews", glb.views},
      {"buffers", {{{"byteLength", 0}}}}};
  while (glb.bin.size() % 4 != 0) glb.bin.push_back('\0');
  gltf["buffers"][0]["byteLength"] = glb.bin.size();
  std::string json = gltf.dump();
  while (json.size() % 4 != 0) json.push_back(' ');
  auto u32 = [](std::string& out, uint32_t v) {
    for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  };
  std::string file;
  const uint64_t total = 12 + 8 + json.size() + 8 + glb.bin.size();
  RRR_CHECK(total < (uint64_t{1} << 32)) << "scene.glb over 4 GB: lower max_points";
  u32(file, 0x46546C67);  // "glTF"
  u32(file, 2);
  u32(file, static_cast<uint32_t>(total));
  u32(file, static_cast<uint32_t>(json.size()));
  u32(file, 0x4E4F534A);  // "JSON"
  file += json;
  u32(file, static_cast<uint32_t>(glb.bin.size()));
  u32(file, 0x004E4942);  // "BIN\0"
  file += glb.bin;
  WriteFileAtomic(path, file);
  summary.bytes = static_cast<int64_t>(file.size());
  return summary;
}

}  // namespace rrr
