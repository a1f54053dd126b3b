// rrr synth: renders a procedural scene with exact depth and poses (data_loaders/synthetic_scene.h)
// into the per-frame folder layout (color/, depth/, camera/, trajectory.tum).
#include <iostream>

#include "data_loaders/synthetic_scene.h"
#include "rrr/cli/commands.h"

namespace rrr::cli {

void RegisterSynth(CLI::App& app) {
  auto options = std::make_shared<SyntheticSceneOptions>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "synth",
      "Render a synthetic textured room with objects along a moving camera path, with exact depth, intrinsics "
      "and poses: writes color/NNNNNN.png, depth/NNNNNN.npy (float32 z-depth, metres), camera/NNNNNN.npz "
      "(pose = camera-to-world 4x4, OpenCV axes; intrinsics = 3x3) and trajectory.tum. Deterministic per seed.");
  cmd->add_option("--out", *out, "output folder (created)")->required();
  cmd->add_option("--frames", options->frames, "number of frames")->required();
  cmd->add_option("--seed", options->seed, "scene, texture and path seed")->capture_default_str();
  cmd->add_option("--width", options->width, "image width in pixels")->capture_default_str();
  cmd->add_option("--height", options->height, "image height in pixels")->capture_default_str();
  cmd->add_option("--fov", options->fov_degrees, "horizontal field of view in degrees")->capture_default_str();
  cmd->add_option("--objects", options->static_objects, "static spheres and boxes")->capture_default_str();
  cmd->add_option("--moving-objects", options->moving_objects, "spheres that move between frames")
      ->capture_default_str();
  cmd->add_option("--distractor-every", options->distractor_every,
                  "every k-th frame shows another room (off-scene distractor); 0 = none")
      ->capture_default_str();
  cmd->add_option("--step", options->path_step_degrees, "camera advance along its circular path per frame, degrees")
      ->capture_default_str();
  cmd->callback([options, out] {
    options->Check();
    const int frames = WriteSyntheticSequence(*options, *out);
    std::cout << "wrote " << frames << " frames (" << options->width << "x" << options->height << ", seed "
              << options->seed << ") to " << *out << std::endl;
  });
}

}  // namespace rrr::cli
