// rrr view: a local web page for an output folder of rrr reconstruct / rrr demo, finished or still
// being written (rrr/viewer; docs/viewer.md).
#include <cstdio>

#include "rrr/cli/commands.h"
#include "rrr/viewer/viewer_server.h"

namespace rrr::cli {

void RegisterView(CLI::App& app) {
  auto options = std::make_shared<ViewerOptions>();
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "view",
      "Serve a web page showing an output folder of `rrr reconstruct`: the point cloud, camera frustums "
      "(keyframes and rejected frames marked) and trajectory, a time slider that plays the reconstruction, and "
      "each frame's image, depth, confidence and log entries; a folder still being written is followed live. "
      "Open the printed URL in a browser; Ctrl-C stops the server (docs/viewer.md)");
  cmd->add_option("dir", *dir, "output folder")->required();
  cmd->add_option("--host", options->host, "address to listen on (loopback by default; 0.0.0.0 = every interface)")
      ->capture_default_str();
  cmd->add_option("--port", options->port, "port (0 = any free port)")->capture_default_str();
  cmd->add_option("--gt", options->ground_truth, "ground-truth trajectory shown Sim(3)-aligned (as rrr eval-traj)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--gt-format", options->ground_truth_format, "tum or kitti")
      ->check(CLI::IsMember({"tum", "kitti"}))
      ->capture_default_str();
  cmd->add_option("--point-budget", options->point_budget, "points the page loads in all")->capture_default_str();
  cmd->callback([options, dir] {
    ViewerServer server(*dir, *options);
    std::printf("rrr view: serving %s at %s (Ctrl-C stops)\n", dir->c_str(), server.url().c_str());
    std::fflush(stdout);
    server.Serve();
  });
}

}  // namespace rrr::cli
