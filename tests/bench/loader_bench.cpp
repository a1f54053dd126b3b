// loader_bench: synthetic-scene clips per second through the data layer (render = "load", view
// preprocessing with the official R^3 resize/crop, ImageNet normalisation, colour augmentation,
// scene normalisation), with the prefetcher off (synchronous) and with 1 and 2 worker threads.
// Results are recorded in docs/datasets.md. Not registered with ctest.
#include <chrono>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "data_loaders/clip_prefetcher.h"
#include "data_loaders/synthetic_scene.h"

int main(int argc, char** argv) {
  CLI::App app{"Clips per second of the data layer on synthetic scenes"};
  int width = 320, height = 240, frames = 48, scenes = 4, batches = 12;
  std::vector<int> threads = {0, 1, 2};
  std::string resize = "r3";
  app.add_option("--width", width, "synthetic image width")->capture_default_str();
  app.add_option("--height", height, "synthetic image height")->capture_default_str();
  app.add_option("--frames", frames, "frames per scene")->capture_default_str();
  app.add_option("--scenes", scenes, "scenes")->capture_default_str();
  app.add_option("--batches", batches, "batches timed per setting")->capture_default_str();
  app.add_option("--threads", threads, "prefetcher thread counts to time (0 = synchronous)");
  app.add_option("--resize", resize, "r3 or da3")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::vector<rrr::SequencePtr> seqs;
  for (int s = 0; s < scenes; ++s) {
    rrr::SyntheticSceneOptions o;
    o.width = width;
    o.height = height;
    o.frames = frames;
    o.seed = s;
    seqs.push_back(rrr::MakeSyntheticSequence(o, "scene_" + std::to_string(s)));
  }
  rrr::ClipSamplerOptions co;
  co.min_views = 4;
  co.max_views = 8;
  co.frames_per_batch = 16;
  const rrr::ClipSampler sampler(seqs, co);
  std::printf("%dx%d synthetic frames, clips of 4..8 views, batches of <= 16 frames, resize %s, %d batches\n", width,
              height, resize.c_str(), batches);
  std::printf("%-10s %10s %10s %12s %12s\n", "threads", "clips", "frames", "clips/s", "frames/s");
  for (int t : threads) {
    rrr::ClipPrefetcherOptions po;
    po.threads = t;
    po.preprocess.resize = resize;
    po.preprocess.augment = true;
    rrr::ClipPrefetcher prefetcher(sampler, 0, po);
    rrr::LoadedBatch batch;
    int clips = 0, views = 0, done = 0;
    const auto start = std::chrono::steady_clock::now();
    while (done < batches && prefetcher.Next(&batch)) {
      ++done;
      clips += static_cast<int>(batch.size());
      for (const auto& c : batch) views += static_cast<int>(c.views.size());
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%-10d %10d %10d %12.2f %12.2f\n", t, clips, views, clips / seconds, views / seconds);
  }
  return 0;
}
