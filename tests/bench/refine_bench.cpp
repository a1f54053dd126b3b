// refine_bench: wall time of the pose-graph refinement (Ceres, Levenberg-Marquardt, sparse normal
// Cholesky, one thread) on the generated graphs of tests/refine, with the largest pose difference
// to the optima of rrr's earlier L-BFGS solver recorded in tests/data/refine/lbfgs_optima.json.
// docs/streaming.md reports the times before and after the switch.
#include <chrono>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "rrr/refine/pose_graph.h"
#include "tests/refine/pose_graph_test_util.h"

int main() {
  std::ifstream in(std::string(RRR_TEST_DATA_DIR) + "/refine/lbfgs_optima.json");
  const nlohmann::json optima = nlohmann::json::parse(in);
  const rrr::PoseGraphOptions o;
  for (const char* name : {"window4_40", "all_pairs_20", "all_pairs_60", "window4_100"}) {
    const nlohmann::json& rec = optima.at(name);
    const int n = rec.at("nodes").get<int>();
    const rrr::PoseGraph initial = rrr::testing::MakeGraph(n, rec.at("window").get<int>(), rec.at("noise").get<double>(),
                                                           rec.at("corrupt_every").get<int>(), 0.05, 0.1,
                                                           rec.at("seed").get<unsigned>());
    double best_ms = 1e300;
    rrr::PoseGraph refined;
    rrr::PoseGraphReport report;
    for (int repeat = 0; repeat < 3; ++repeat) {
      refined = initial;
      const auto t0 = std::chrono::steady_clock::now();
      report = rrr::RefinePoseGraph(refined, o);
      best_ms = std::min(best_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    double diff = 0.0;
    for (int i = 0; i < n; ++i) {
      const std::vector<double> p = rec.at("cam_from_world_3x4").at(i).get<std::vector<double>>();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) diff = std::max(diff, std::abs(refined.cam_from_world[i].rotation()(r, c) - p[4 * r + c]));
        diff = std::max(diff, std::abs(refined.cam_from_world[i].translation()[r] - p[4 * r + 3]));
      }
    }
    std::cout << nlohmann::json{{"graph", name}, {"edges", initial.edges.size()}, {"ms_best_of_3", best_ms},
                                {"iterations", report.iterations}, {"termination", report.termination},
                                {"final_cost", report.final_cost}, {"recorded_lbfgs_cost", rec.at("final_cost")},
                                {"max_pose_difference_to_lbfgs", diff}}
                     .dump()
              << std::endl;
  }
}
