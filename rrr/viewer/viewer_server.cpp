// rrr/viewer/viewer_server: see viewer_server.h.
#include "rrr/viewer/viewer_server.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <numeric>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/log.h"
#include "rrr/core/options.h"
#include "rrr/export/output_folder.h"
#include "rrr/geometry/alignment.h"
#include "rrr/io/trajectory_io.h"

// Last: httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen's headers included after it.
#include <httplib.h>

#ifndef RRR_DEFAULT_THREE_DIR
#define RRR_DEFAULT_THREE_DIR ""
#endif

namespace rrr {
namespace viewer_assets {
extern const char* const kIndexHtml;
extern const char* const kViewerJs;
}  // namespace viewer_assets

namespace fs = std::filesystem;

std::string SafeFileBelow(const std::string& root, const std::string& relative) {
  if (relative.empty() || relative[0] == '/' || relative.find('\0') != std::string::npos) return "";
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return "";
  const fs::path target = fs::canonical(base / relative, ec);  // resolves "..", symlinks
  if (ec) return "";
  const fs::path inside = target.lexically_relative(base);
  if (inside.empty() || *inside.begin() == "..") return "";
  if (!fs::is_regular_file(target, ec)) return "";
  return target.string();
}

namespace {

std::string MimeType(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".json") return "application/json";
  if (ext == ".js") return "text/javascript";
  if (ext == ".glb") return "model/gltf-binary";
  if (ext == ".jsonl" || ext == ".tum" || ext == ".txt" || ext == ".yaml") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

// JSON objects, one per line of `text`, that parse (a line being written is skipped).
nlohmann::json JsonLines(const std::string& text) {
  nlohmann::json out = nlohmann::json::array();
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const size_t start = line.find('{');
    if (start == std::string::npos) continue;
    std::string object = line.substr(start);
    while (!object.empty() && (object.back() == ',' || std::isspace(static_cast<unsigned char>(object.back())))) {
      object.pop_back();
    }
    const nlohmann::json j = nlohmann::json::parse(object, nullptr, false);
    if (j.is_object()) out.push_back(j);
  }
  return out;
}

std::string ReadIfExists(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "";
  try {
    return ReadFileToString(path.string());
  } catch (const InputError&) {
    return "";
  }
}

struct FrameInfo {
  std::string stem;
  Rigid3 world_from_cam;
  PinholeIntrinsics intrinsics;
  int width = 0, height = 0;
};

}  // namespace

struct ViewerServer::Impl {
  std::string dir, three_dir;
  ViewerOptions options;
  Trajectory ground_truth;
  httplib::Server server;
  int port = 0;
  std::mutex mutex;
  std::vector<FrameInfo> frames;  // read so far; a folder being written grows

  // Reads the camera files that appeared since the last call.
  void Refresh() {
    int64_t count = static_cast<int64_t>(frames.size());
    while (fs::exists(fs::path(dir) / "camera" / (OutputIndexStem(count) + ".npz"))) ++count;
    if (count == static_cast<int64_t>(frames.size())) return;
    try {
      const OutputFolder folder(dir, count);
      for (int64_t i = static_cast<int64_t>(frames.size()); i < count; ++i) {
        const OutputFrame f = folder.Read(i, false, false);
        FrameInfo info{f.stem, f.world_from_cam, f.intrinsics, 0, 0};
        std::tie(info.width, info.height) = folder.ImageSize(i);
        if (info.width == 0) {
          info.width = static_cast<int>(std::lround(2 * f.intrinsics.cx));
          info.height = static_cast<int>(std::lround(2 * f.intrinsics.cy));
        }
        frames.push_back(info);
      }
    } catch (const InputError& e) {
      // A file being written or a torn trajectory line: the next poll reads it again.
      RRR_LOG(kDebug) << "rrr view: " << e.what();
    }
  }

  static std::string OutputIndexStem(int64_t i) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%06lld", static_cast<long long>(i));
    return buf;
  }

  nlohmann::json FramesJson() {
    std::lock_guard<std::mutex> lock(mutex);
    Refresh();
    nlohmann::json list = nlohmann::json::array();
    for (size_t i = 0; i < frames.size(); ++i) {
      const FrameInfo& f = frames[i];
      const Eigen::Matrix4d m = f.world_from_cam.Matrix();
      std::vector<double> pose(16);
      for (int k = 0; k < 16; ++k) pose[static_cast<size_t>(k)] = m(k / 4, k % 4);
      list.push_back({{"index", i},
                      {"stem", f.stem},
                      {"pose", pose},
                      {"intrinsics", {f.intrinsics.fx, f.intrinsics.fy, f.intrinsics.cx, f.intrinsics.cy}},
                      {"width", f.width},
                      {"height", f.height}});
    }
    // The run's events and statistics: the finished files, else the working files of a running
    // stream-mode run (resume/*.part, one JSON object per line).
    const fs::path d(dir);
    const bool finished = fs::exists(d / "keyframes.json");
    nlohmann::json events = nlohmann::json::array();
    if (finished) {
      const nlohmann::json k = nlohmann::json::parse(ReadIfExists(d / "keyframes.json"), nullptr, false);
      if (k.is_object() && k.contains("events") && k["events"].is_array()) events = k["events"];
    } else {
      events = JsonLines(ReadIfExists(d / "resume" / "keyframes.json.part"));
    }
    const std::string stats = fs::exists(d / "run_stats.jsonl") ? ReadIfExists(d / "run_stats.jsonl")
                                                                : ReadIfExists(d / "resume" / "run_stats.jsonl.part");
    return {{"count", frames.size()},
            {"frames", list},
            {"events", events},
            {"stats", JsonLines(stats)},
            {"finished", finished}};
  }

  // Frame `index`'s points as float32 x y z r g b q.
  std::string PointsOf(int64_t index, int64_t max_points) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      Refresh();
      if (index < 0 || index >= static_cast<int64_t>(frames.size())) return "";
    }
    const OutputFrame f = OutputFolder(dir, index + 1).Read(index, true, true);
    if (f.depth.empty()) return "";
    const int64_t pixels = static_cast<int64_t>(f.width) * f.height;
    const int stride = std::max(
        1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(pixels) / std::max<int64_t>(max_points, 1)))));
    std::vector<int64_t> kept;
    for (int v = 0; v < f.height; v += stride) {
      for (int u = 0; u < f.width; u += stride) {
        const int64_t p = static_cast<int64_t>(v) * f.width + u;
        const float d = f.depth[static_cast<size_t>(p)];
        if (d > 0.0f && std::isfinite(d)) kept.push_back(p);
      }
    }
    // Confidence ranks within the frame: the page's slider keeps the top fraction of each frame.
    std::vector<size_t> order(kept.size());
    std::iota(order.begin(), order.end(), size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return f.confidence[static_cast<size_t>(kept[a])] < f.confidence[static_cast<size_t>(kept[b])];
    });
    std::vector<float> rank(kept.size());
    for (size_t r = 0; r < order.size(); ++r) {
      rank[order[r]] = order.size() > 1 ? static_cast<float>(r) / static_cast<float>(order.size() - 1) : 1.0f;
    }
    std::vector<float> out;
    out.reserve(kept.size() * 7);
    for (size_t k = 0; k < kept.size(); ++k) {
      const int64_t p = kept[k];
      const int u = static_cast<int>(p % f.width), v = static_cast<int>(p / f.width);
      const Eigen::Vector3d x =
          f.world_from_cam * (static_cast<double>(f.depth[static_cast<size_t>(p)]) * f.intrinsics.Ray(u, v));
      float rgb[3] = {0.7f, 0.7f, 0.7f};
      if (!f.color.pixels.empty()) {
        for (int c = 0; c < 3; ++c) rgb[c] = f.color.pixels[static_cast<size_t>(p) * 3 + c] / 255.0f;
      }
      out.insert(out.end(), {static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z()), rgb[0],
                             rgb[1], rgb[2], rank[k]});
    }
    return std::string(reinterpret_cast<const char*>(out.data()), out.size() * sizeof(float));
  }

  nlohmann::json GroundTruthJson() {
    nlohmann::json out = nlohmann::json::array();
    if (ground_truth.world_from_cam.empty()) return out;
    try {
      const Trajectory est = ReadTumTrajectory((fs::path(dir) / "trajectory.tum").string());
      std::vector<Eigen::Vector3d> gt_points, est_points;
      for (size_t i = 0; i < est.size(); ++i) {
        for (size_t j = 0; j < ground_truth.size(); ++j) {
          if (std::abs(ground_truth.timestamps[j] - est.timestamps[i]) <= 0.01) {
            gt_points.push_back(ground_truth.world_from_cam[j].translation());
            est_points.push_back(est.world_from_cam[i].translation());
            break;
          }
        }
      }
      if (gt_points.size() < 3) return out;
      const Sim3 gt_to_est = UmeyamaAlignment(gt_points, est_points, true);
      for (const Rigid3& pose : ground_truth.world_from_cam) {
        const Eigen::Vector3d p = gt_to_est * pose.translation();
        out.push_back({p.x(), p.y(), p.z()});
      }
    } catch (const InputError& e) {
      RRR_LOG(kDebug) << "rrr view: no aligned ground truth yet: " << e.what();
    }
    return out;
  }
};

ViewerServer::ViewerServer(const std::string& dir, const ViewerOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "", "no such folder", "an output folder of rrr reconstruct");
  m.dir = fs::canonical(dir).string();
  RequireOption(options.port >= 0 && options.port <= 65535, "--port", "out of range", "0 (any free port) .. 65535");
  RequireOption(options.point_budget >= 1, "--point-budget", "must be positive", "an integer >= 1");
  m.three_dir = options.three_dir;
  if (m.three_dir.empty() && std::getenv("RRR_THREE_DIR") != nullptr) m.three_dir = std::getenv("RRR_THREE_DIR");
  if (m.three_dir.empty()) m.three_dir = RRR_DEFAULT_THREE_DIR;
  if (!fs::exists(fs::path(m.three_dir) / "build" / "three.module.js")) {
    throw InputError(
        m.three_dir.empty() ? "three.js" : m.three_dir, "build/three.module.js", "missing",
        "three.js's npm package (bash scripts/setup.sh installs it into tools/npm/; or set RRR_THREE_DIR)");
  }
  if (!options.ground_truth.empty()) {
    m.ground_truth = ReadTrajectory(options.ground_truth, ParseTrajectoryFormat(options.ground_truth_format));
  }

  httplib::Server& s = m.server;
  // httplib's default socket options include SO_REUSEPORT, with which a second server on a taken
  // port binds silently and shares it: SO_REUSEADDR alone (a restart may reuse the port at once).
  s.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<const void*>(&yes), sizeof(yes));
  });
  s.set_payload_max_length(1 << 16);  // GET only: nothing large is ever sent to it
  s.set_read_timeout(5, 0);
  s.set_keep_alive_max_count(100);
  s.set_logger([](const httplib::Request& req, const httplib::Response& res) {
    RRR_LOG(kDebug) << "rrr view: " << req.method << " " << req.path << " " << res.status;
  });
  s.Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(viewer_assets::kIndexHtml, "text/html; charset=utf-8");
  });
  s.Get("/viewer.js", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(viewer_assets::kViewerJs, "text/javascript");
  });
  auto serve_below = [](const std::string& root, const std::string& relative, httplib::Response& res) {
    const std::string path = SafeFileBelow(root, relative);
    if (path.empty()) {
      res.status = 404;
      res.set_content("not found\n", "text/plain");
      return;
    }
    res.set_content(ReadFileToString(path), MimeType(path));
    res.set_header("Cache-Control", "no-cache");
  };
  s.Get(R"(/files/(.+))", [&m, serve_below](const httplib::Request& req, httplib::Response& res) {
    serve_below(m.dir, req.matches[1], res);
  });
  // three.js: its module build and the add-ons the page imports.
  s.Get(R"(/three/((build|examples/jsm)/.+))", [&m, serve_below](const httplib::Request& req, httplib::Response& res) {
    serve_below(m.three_dir, req.matches[1], res);
  });
  s.Get("/api/frames", [&m](const httplib::Request&, httplib::Response& res) {
    res.set_content(m.FramesJson().dump(), "application/json");
  });
  s.Get(R"(/api/points/(\d{1,9}))", [&m](const httplib::Request& req, httplib::Response& res) {
    int64_t max_points = 4000;
    if (req.has_param("max")) {
      try {
        max_points = std::clamp<int64_t>(std::stoll(req.get_param_value("max")), 1, 1 << 22);
      } catch (const std::exception&) {
        res.status = 400;
        return;
      }
    }
    try {
      const std::string bytes = m.PointsOf(std::stoll(req.matches[1]), max_points);
      if (bytes.empty()) {
        res.status = 404;
        return;
      }
      res.set_content(bytes, "application/octet-stream");
    } catch (const InputError& e) {
      res.status = 404;
      res.set_content(std::string(e.what()) + "\n", "text/plain");
    }
  });
  s.Get("/api/ground_truth", [&m](const httplib::Request&, httplib::Response& res) {
    res.set_content(m.GroundTruthJson().dump(), "application/json");
  });
  s.Get("/api/options", [&m](const httplib::Request&, httplib::Response& res) {
    res.set_content(nlohmann::json({{"point_budget", m.options.point_budget}, {"folder", m.dir}}).dump(),
                    "application/json");
  });
  if (options.port == 0) {
    m.port = s.bind_to_any_port(options.host);
  } else {
    m.port = s.bind_to_port(options.host, options.port) ? options.port : -1;
  }
  if (m.port <= 0) {
    throw InputError("--port", std::to_string(options.port),
                     "cannot listen on " + options.host + ":" + std::to_string(options.port) +
                         " (the port is taken, or the address is not this machine's)",
                     "a free port (--port N, or --port 0 for any free one)");
  }
}

ViewerServer::~ViewerServer() = default;

int ViewerServer::port() const { return impl_->port; }

std::string ViewerServer::url() const {
  const std::string host = impl_->options.host == "0.0.0.0" ? "127.0.0.1" : impl_->options.host;
  return "http://" + host + ":" + std::to_string(impl_->port) + "/";
}

void ViewerServer::Serve() { impl_->server.listen_after_bind(); }

void ViewerServer::Stop() { impl_->server.stop(); }

}  // namespace rrr
