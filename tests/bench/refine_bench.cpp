// refine_bench: wall time of the pose-graph refinement (Ceres, Levenberg-Marquardt, sparse normal
// Cholesky, one thread) on the generated graphs of tests/refine, with the largest pose difference
// to the optima of rrr's earlier L-BFGS solver recorded in tests/data/refine/lbfgs_optima.json.
// docs/streaming.md reports the times before and after the switch.
#include <chrono>
#include <iostream>

#include <nlohmann/json.hpp>

#include "tests/refine/recorded_optima.h"

int main() {
  const nlohmann::json optima = rrr::testing::ReadRecordedOptima(RRR_TEST_DATA_DIR);
  const rrr::PoseGraphOptions o;
  for (const char* name : {"window4_40", "all_pairs_20", "all_pairs_60", "window4_100"}) {
    const nlohmann::json& rec = optima.at(name);
    const rrr::PoseGraph initial = rrr::testing::RecordedGraph(rec);
    double best_ms = 1e300;
    rrr::PoseGraph refined;
    rrr::PoseGraphReport report;
    for (int repeat = 0; repeat < 3; ++repeat) {
      refined = initial;
      const auto t0 = std::chrono::steady_clock::now();
      report = rrr::RefinePoseGraph(refined, o);
      best_ms =
          std::min(best_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::cout << nlohmann::json{{"graph", name},
                                {"edges", initial.edges.size()},
                                {"ms_best_of_3", best_ms},
                                {"iterations", report.iterations},
                                {"termination", report.termination},
                                {"final_cost", report.final_cost},
                                {"recorded_lbfgs_cost", rec.at("final_cost")},
                                {"max_pose_difference_to_lbfgs", rrr::testing::MaxDifferenceToRecorded(refined, rec)}}
                     .dump()
              << std::endl;
  }
}
