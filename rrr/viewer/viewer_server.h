// rrr/viewer/viewer_server: `rrr view`, a local web page for an output folder of `rrr reconstruct`
// (docs/viewer.md). An HTTP server (cpp-httplib) serves the page (rrr/viewer/web/, compiled into
// the program), three.js from its npm package (installed by scripts/setup.sh), the folder's files,
// and a small JSON / binary API the page polls, so that a folder still being written is followed
// live.
//
// Safe by default: it binds to loopback unless told otherwise, answers GET only, serves regular
// files below the folder alone (the canonical path, symlinks resolved, must stay inside it: `..`,
// %2e%2e, absolute paths and symlinks pointing out get 403 / 404; no directory listings), caps
// request sizes, and says so when the port is taken.
//
// API (all read-only):
//   /api/frames        {"count", "frames": [{"index", "stem", "pose" (c2w, 16 row-major),
//                      "intrinsics" [fx, fy, cx, cy], "width", "height"}], "events" (keyframes.json's
//                      frame / admission / rejection entries once the run has written it), "stats"
//                      (run_stats.jsonl lines), "finished"}
//   /api/points/N?max=K  frame N's points: float32 x y z r g b q per point (colour in [0, 1], q the
//                      point's confidence rank in its frame, 0..1), at most K points (a pixel stride)
//   /api/ground_truth  the --gt trajectory's camera centres, Sim(3)-aligned to trajectory.tum
//                      (timestamps within 0.01), as [[x, y, z], ...]; [] without one
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace rrr {

struct ViewerOptions {
  std::string host = "127.0.0.1";           // loopback; 0.0.0.0 serves every interface
  int port = 8080;                          // 0: any free port
  std::string ground_truth;                 // a trajectory file shown aligned, or empty
  std::string ground_truth_format = "tum";  // tum | kitti
  std::string three_dir;          // three.js's npm package folder; empty: RRR_THREE_DIR, else the build's default
  int64_t point_budget = 400000;  // points the page loads in all (divided among the frames it sees first)
};

class ViewerServer {
 public:
  // Checks the folder, the ground truth and three.js, and binds the port (InputError when it is taken).
  ViewerServer(const std::string& dir, const ViewerOptions& options);
  ~ViewerServer();
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  int port() const;
  std::string url() const;
  // Answers requests until Stop() (another thread) or a signal handler calling it.
  void Serve();
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The canonical path of `relative` inside `root` when it names an existing regular file there (no
// escape through "..", an absolute path or a symlink), else "".
std::string SafeFileBelow(const std::string& root, const std::string& relative);

}  // namespace rrr
