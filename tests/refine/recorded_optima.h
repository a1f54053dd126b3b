// tests/refine/recorded_optima: the optima of rrr's earlier L-BFGS pose-graph solver
// (tests/data/refine/lbfgs_optima.json, see its README), shared by the test and the benchmark that
// compare the Ceres solver with them.
#pragma once

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rrr/refine/pose_graph.h"
#include "tests/refine/pose_graph_test_util.h"

namespace rrr::testing {

inline nlohmann::json ReadRecordedOptima(const std::string& test_data_dir) {
  std::ifstream in(test_data_dir + "/refine/lbfgs_optima.json");
  return nlohmann::json::parse(in);
}

// The generated graph a record was refined from, at its initial poses.
inline PoseGraph RecordedGraph(const nlohmann::json& record) {
  return MakeGraph(record.at("nodes").get<int>(), record.at("window").get<int>(), record.at("noise").get<double>(),
                   record.at("corrupt_every").get<int>(), 0.05, 0.1, record.at("seed").get<unsigned>());
}

// The largest difference of any pose entry (rotation or translation) to the recorded optimum.
inline double MaxDifferenceToRecorded(const PoseGraph& refined, const nlohmann::json& record) {
  double worst = 0.0;
  for (std::size_t i = 0; i < refined.cam_from_world.size(); ++i) {
    const std::vector<double> p = record.at("cam_from_world_3x4").at(i).get<std::vector<double>>();
    const Rigid3& pose = refined.cam_from_world[i];
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) worst = std::max(worst, std::abs(pose.rotation()(row, col) - p[4 * row + col]));
      worst = std::max(worst, std::abs(pose.translation()[row] - p[4 * row + 3]));
    }
  }
  return worst;
}

}  // namespace rrr::testing
