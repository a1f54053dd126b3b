// stream_memory_bench: back-end memory and time per frame over a 10,000-frame simulated stream
// (paper preset, default noise) on a synthetic room-scale trajectory that keeps exploring and
// revisiting. Prints one JSON line per sample; docs/streaming.md reports the numbers.
#include <cmath>
#include <iostream>

#include <nlohmann/json.hpp>

#include "rrr/geometry/rotation.h"
#include "rrr/stream/stream_simulator.h"
#include "tests/stream/long_trajectory.h"

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 10000;
  const rrr::Trajectory gt = rrr::testing::LongRoomTrajectory(frames);
  const rrr::SimulationResult r = rrr::SimulateStream(gt, rrr::StreamPreset("paper"), rrr::SimulatorOptions(), 1000);
  for (const rrr::MemorySample& s : r.memory) {
    std::cout << nlohmann::json{{"frame", s.frame},
                                {"backend_bytes", s.backend_bytes},
                                {"resident_bytes", s.resident_bytes}}
                     .dump()
              << "\n";
  }
  std::cout << nlohmann::json{{"stream_frames", r.stream_frames},
                              {"seconds", r.seconds},
                              {"ms_per_frame", 1e3 * r.seconds / r.stream_frames},
                              {"peak_context", r.peak_context},
                              {"keyframes", r.keyframe_admissions},
                              {"resets", r.resets}}
                   .dump()
            << std::endl;
}
