// eval/paper_tables: the paper's tables from one command (see the header).
#include "eval/paper_tables.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "eval/benchmark_common.h"
#include "eval/benchmark_run.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/log.h"

namespace rrr {

namespace {

// Columns "group metric" of one benchmark, each read from `values[k]` of its results.json.
void AddColumns(PaperTable& t, const std::string& benchmark, const std::string& group,
                const std::vector<std::pair<std::string, std::string>>& header_value, int decimals) {
  for (const auto& [header, value] : header_value) t.columns.push_back({benchmark, group, header, value, decimals});
}

PaperTable MakeTable(const std::string& name) {
  PaperTable t;
  t.name = name;
  const std::vector<std::pair<std::string, std::string>> pose = {
      {"ATE", "ate"}, {"RPE-T", "rpe_trans"}, {"RPE-R", "rpe_rot_deg"}};
  const std::vector<std::pair<std::string, std::string>> pointmap = {{"Acc mean", "acc"},   {"Acc med.", "acc_med"},
                                                                     {"Comp mean", "comp"}, {"Comp med.", "comp_med"},
                                                                     {"NC mean", "nc"},     {"NC med.", "nc_med"}};
  if (name == "pose") {
    t.title = "Camera pose estimation";
    t.label = "tab:pose_online";
    AddColumns(t, "sintel_pose", "Sintel", pose, 3);
    AddColumns(t, "tum_dynamics_pose", "TUM-dynamics", pose, 3);
    AddColumns(t, "scannet_pose", "ScanNet", pose, 3);
    t.rows.push_back({"R^3",
                      {},
                      std::nullopt,
                      {0.115, 0.068, 0.548, 0.018, 0.010, 0.320, 0.038, 0.016, 0.480},
                      {0.130, 0.047, 0.523, 0.012, 0.009, 0.318, 0.037, 0.015, 0.472}});
  } else if (name == "pointmap") {
    t.title = "Sparse-view point-map reconstruction";
    t.label = "tab:pointmap_sparse";
    AddColumns(t, "sevenscenes_pointmap", "7-Scenes", pointmap, 3);
    AddColumns(t, "nrgbd_pointmap", "NRGBD", pointmap, 3);
    t.rows.push_back({"R^3",
                      {},
                      std::nullopt,
                      {0.092, 0.038, 0.093, 0.040, 0.755, 0.868, 0.047, 0.022, 0.050, 0.020, 0.883, 0.991},
                      {0.081, 0.043, 0.070, 0.027, 0.770, 0.881, 0.038, 0.020, 0.044, 0.019, 0.887, 0.990}});
  } else if (name == "video-depth") {
    t.title = "Video depth estimation";
    t.label = "tab:video_depth";
    const std::vector<std::pair<std::string, std::string>> depth = {{"Abs Rel", "abs_rel"},
                                                                    {"delta<1.25", "delta_1_25"}};
    AddColumns(t, "sintel_depth", "Sintel", depth, 3);
    AddColumns(t, "bonn_depth", "Bonn", depth, 3);
    AddColumns(t, "kitti_depth", "KITTI", depth, 3);
    t.rows.push_back({"R^3", {}, std::nullopt, {0.410, 0.479, 0.102, 0.880, 0.130, 0.845}, {}});
  } else if (name == "long-sequence") {
    t.title = "Long-sequence reconstruction on 7-Scenes";
    t.label = "tab:scalability";
    t.benchmark_sets = {"sevenscenes_pointmap_long:lengths=[200,500,1000]"};
    for (const auto& [index, length] :
         std::vector<std::pair<std::string, std::string>>{{"0", "200"}, {"1", "500"}, {"2", "1000"}}) {
      AddColumns(t, "sevenscenes_pointmap_long", "Length " + length,
                 {{"Acc", "lengths/" + index + "/acc"},
                  {"Comp", "lengths/" + index + "/comp"},
                  {"NC", "lengths/" + index + "/nc"}},
                 3);
    }
    t.rows.push_back({"R^3", {}, std::nullopt, {0.021, 0.018, 0.600, 0.022, 0.017, 0.562, 0.022, 0.017, 0.538}, {}});
  } else if (name == "dl3dv") {
    t.title = "Long-sequence camera trajectory accuracy on DL3DV-Benchmark (win rate not computed)";
    t.label = "tab:dl3dv_pose";
    t.columns.push_back({"dl3dv_pose", "DL3DV", "ATE-norm (%)", "ate_norm_pct", 2});
    t.columns.push_back({"dl3dv_pose", "DL3DV", "ATE-RMSE", "ate", 3});
    t.columns.push_back({"dl3dv_pose", "DL3DV", "Rot RMSE (deg)", "rot_rmse_deg", 2});
    t.rows.push_back({"R^3", {}, std::nullopt, {1.16, 0.155, 1.79}, {}});
  } else if (name == "robustness") {
    t.title = "Robustness with distractors (mean over the Small / Medium / Large settings)";
    t.label = "tab:robustness";
    AddColumns(t, "eth3d_robustness", "ETH3D", {{"ATE", "settings/*/ate"}, {"SR", "settings/*/success_rate"}}, 3);
    AddColumns(t, "robustnerf_robustness", "RobustNeRF", {{"ATE", "settings/*/ate"}, {"SR", "settings/*/success_rate"}},
               3);
    t.rows.push_back({"R^3 + reject", {}, std::nullopt, {0.244, 1.000, 0.152, 0.986}, {}});
  } else if (name == "aggregation-ablation") {
    t.title = "Aggregation strategy";
    t.label = "tab:abl_aggregation (left)";
    t.columns.push_back({"tum_dynamics_pose", "TUM", "ATE", "ate", 4});
    t.columns.push_back({"sintel_pose", "Sintel", "ATE", "ate", 4});
    t.columns.push_back({"scannet_pose", "ScanNet", "ATE", "ate", 4});
    t.columns.push_back({"", "Avg.", "ATE", "row_mean", 4});
    auto variant = [&](const std::string& row, std::vector<std::string> overrides, std::vector<double> paper) {
      t.rows.push_back({row, std::move(overrides), ReconstructionMode::kStream, std::move(paper), {}});
    };
    variant("Top-1", {"stream.aggregation.top_k=1"}, {0.0199, 0.1272, 0.0401, 0.0624});
    variant("Top-5", {"stream.aggregation.top_k=5"}, {0.0188, 0.1177, 0.0392, 0.0586});
    variant("Top-10", {"stream.aggregation.top_k=10"}, {0.0183, 0.1153, 0.0387, 0.0574});
    variant("All-avg", {"stream.aggregation.top_k=0"}, {0.0179, 0.1152, 0.0384, 0.0572});
    // PGO on top of the all-reference aggregate: the refined trajectory is scored.
    variant("+ PGO", {"stream.aggregation.top_k=0", "stream.refine_at_end=true"}, {0.0179, 0.1142, 0.0381, 0.0567});
    for (const char* b : {"tum_dynamics_pose", "sintel_pose", "scannet_pose"}) {  // score the refined poses
      t.rows.back().benchmark_sets.push_back(std::string(b) + ":prediction_source=trajectory_refined");
    }
  } else if (name == "threshold-ablation") {
    t.title = "Acceptance threshold tau (ScanNet ATE at 100 / 300 / 500 / 800 / 1000 frames)";
    t.label = "tab:abl_aggregation (right)";
    t.benchmark_sets = {"scannet_pose_long:lengths=[100,300,500,800,1000]"};
    const std::vector<std::string> lengths = {"100", "300", "500", "800", "1k"};
    for (std::size_t k = 0; k < lengths.size(); ++k) {
      t.columns.push_back({"scannet_pose_long", "ScanNet", lengths[k], "lengths/" + std::to_string(k) + "/ate", 3});
    }
    const std::vector<std::pair<std::string, std::vector<double>>> taus = {
        {"0.96", {0.066, 0.200, 0.270, 0.334, 0.357}},
        {"0.97", {0.061, 0.180, 0.250, 0.306, 0.332}},
        {"0.98", {0.061, 0.171, 0.245, 0.295, 0.318}},
        {"0.99", {0.068, 0.172, 0.246, 0.300, 0.329}}};
    for (const auto& [tau, paper] : taus) {
      t.rows.push_back(
          {"tau " + tau, {"stream.keyframes.novelty_threshold=" + tau}, ReconstructionMode::kStream, paper, {}});
    }
  } else {
    std::string names;
    for (const auto& n : PaperTableNames()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("option", "--table", "unknown table '" + name + "'", names);
  }
  return t;
}

// "Top-1" -> "top_1": the row's folder under OUT.
std::string Slug(const std::string& name) {
  std::string s;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!s.empty() && s.back() != '_') {
      s += '_';
    }
  }
  while (!s.empty() && s.back() == '_') s.pop_back();
  return s.empty() ? "row" : s;
}

std::string RowFolder(const PaperTable& t, const PaperTableRow& row) {
  return t.rows.size() == 1 ? "run" : Slug(row.name);
}

// The distinct benchmarks of the table's columns, in column order.
std::vector<std::string> TableBenchmarks(const PaperTable& t) {
  std::vector<std::string> names;
  for (const auto& c : t.columns) {
    if (!c.benchmark.empty() && std::find(names.begin(), names.end(), c.benchmark) == names.end())
      names.push_back(c.benchmark);
  }
  return names;
}

// "benchmark:option=value" entries of `sets` that belong to `benchmark`, as option=value.
std::vector<std::string> SetsFor(const std::vector<std::string>& sets, const std::string& benchmark) {
  std::vector<std::string> out;
  for (const std::string& s : sets) {
    const auto colon = s.find(':');
    if (colon != std::string::npos && s.compare(0, colon, benchmark) == 0) out.push_back(s.substr(colon + 1));
  }
  return out;
}

std::string Cell(const PaperTableCell& c, int decimals) { return c.present ? FormatFixed(c.value, decimals) : "n/a"; }

}  // namespace

std::vector<std::string> PaperTableNames() {
  return {"pose",  "pointmap",   "video-depth",          "long-sequence",
          "dl3dv", "robustness", "aggregation-ablation", "threshold-ablation"};
}

PaperTable PaperTableByName(const std::string& name) { return MakeTable(name); }

std::string PaperTableDatasetFolder(const std::string& benchmark) {
  static const std::map<std::string, std::string> folders = {{"sintel_pose", "sintel"},
                                                             {"sintel_depth", "sintel"},
                                                             {"tum_dynamics_pose", "tum"},
                                                             {"tum_dynamics_pose_long", "tum"},
                                                             {"scannet_pose", "scannet"},
                                                             {"scannet_pose_long", "scannet"},
                                                             {"bonn_depth", "bonn"},
                                                             {"kitti_depth", "kitti"},
                                                             {"sevenscenes_pointmap", "7scenes"},
                                                             {"sevenscenes_pointmap_long", "7scenes"},
                                                             {"nrgbd_pointmap", "nrgbd"},
                                                             {"dl3dv_pose", "dl3dv"},
                                                             {"eth3d_robustness", "eth3d"},
                                                             {"robustnerf_robustness", "robustnerf"}};
  const auto it = folders.find(benchmark);
  if (it == folders.end())
    throw InputError("option", "benchmark", "no dataset folder for '" + benchmark + "'", "a benchmark name");
  return it->second;
}

PaperTableCell ResultsValue(const std::string& results_json_text, const std::string& path) {
  const nlohmann::json doc = nlohmann::json::parse(results_json_text, nullptr, false);
  if (doc.is_discarded()) return {};
  std::vector<std::string> keys;
  std::stringstream in(path);
  for (std::string k; std::getline(in, k, '/');) keys.push_back(k);
  // Walks keys[i..] from `node`; '*' averages the rest of the path over an array's elements.
  std::function<PaperTableCell(const nlohmann::json&, std::size_t)> walk = [&](const nlohmann::json& node,
                                                                               std::size_t i) {
    if (i == keys.size()) return node.is_number() ? PaperTableCell{true, node.get<double>()} : PaperTableCell{};
    const std::string& k = keys[i];
    if (k == "*") {
      if (!node.is_array() || node.empty()) return PaperTableCell{};
      double sum = 0.0;
      for (const nlohmann::json& e : node) {
        const PaperTableCell c = walk(e, i + 1);
        if (!c.present) return PaperTableCell{};
        sum += c.value;
      }
      return PaperTableCell{true, sum / static_cast<double>(node.size())};
    }
    if (node.is_array()) {
      if (k.empty() || k.find_first_not_of("0123456789") != std::string::npos) return PaperTableCell{};
      const std::size_t index = std::stoul(k);
      return index < node.size() ? walk(node[index], i + 1) : PaperTableCell{};
    }
    if (!node.is_object() || !node.contains(k)) return PaperTableCell{};
    return walk(node[k], i + 1);
  };
  return walk(doc, 0);
}

PaperTableRun RunPaperTable(const PaperTableRequest& request) {
  PaperTableRun run;
  run.table = PaperTableByName(request.table);
  run.mode = request.reconstruct.mode;
  // The ablations fix their mode per row; the table then reports that mode.
  bool all_rows_fixed = true;
  for (const PaperTableRow& row : run.table.rows) all_rows_fixed = all_rows_fixed && row.mode.has_value();
  if (all_rows_fixed && !run.table.rows.empty()) run.mode = *run.table.rows[0].mode;
  const bool from_checkpoint = !request.reconstruct.checkpoint.empty();
  if (from_checkpoint == !request.predictions.empty()) {
    throw InputError(
        "argument", "--table",
        from_checkpoint ? "--predictions given together with --checkpoint" : "neither --checkpoint nor --predictions",
        "one of the two");
  }
  const PaperTable& t = run.table;
  const std::vector<std::string> benchmarks = TableBenchmarks(t);
  std::map<std::string, std::string> missing;  // benchmark -> reason
  for (const std::string& b : benchmarks) {
    const std::string folder = request.root + "/" + PaperTableDatasetFolder(b);
    if (!std::filesystem::is_directory(folder)) {
      missing[b] = "no dataset folder " + folder;
      run.skipped.push_back(b + ": " + missing[b]);
    }
  }
  for (const PaperTableRow& row : t.rows) {
    std::map<std::string, std::string> results;  // benchmark -> results.json text
    for (const std::string& b : benchmarks) {
      if (missing.count(b)) continue;
      const std::string row_dir = RowFolder(t, row);
      BenchmarkRunRequest r;
      r.benchmark = b;
      r.root = request.root + "/" + PaperTableDatasetFolder(b);
      r.out = request.out + "/" + row_dir + "/" + b;
      r.overrides = SetsFor(t.benchmark_sets, b);
      for (const std::string& o : SetsFor(row.benchmark_sets, b)) r.overrides.push_back(o);
      r.reconstruct = request.reconstruct;
      for (const std::string& o : row.overrides) r.reconstruct.overrides.push_back(o);
      if (row.mode) r.reconstruct.mode = *row.mode;
      if (!from_checkpoint) r.predictions = request.predictions + "/" + row_dir + "/" + b;
      RRR_LOG(kInfo) << "table " << t.name << ": " << b << (t.rows.size() > 1 ? " (" + row.name + ")" : "") << " into "
                     << r.out;
      RunBenchmarkRequest(r);
      results[b] = ReadFileToString(r.out + "/results.json");
    }
    std::vector<PaperTableCell> cells;
    for (const PaperTableColumn& c : t.columns) {
      if (c.benchmark.empty()) {  // row_mean: the mean of the row's other cells, when all are there
        PaperTableCell mean{true, 0.0};
        int n = 0;
        for (const PaperTableCell& x : cells) {
          mean.present = mean.present && x.present;
          mean.value += x.value;
          ++n;
        }
        if (n > 0) mean.value /= n;
        cells.push_back(n > 0 && mean.present ? mean : PaperTableCell{});
        continue;
      }
      const auto it = results.find(c.benchmark);
      cells.push_back(it == results.end() ? PaperTableCell{} : ResultsValue(it->second, c.value));
    }
    run.values.push_back(cells);
  }
  CreateDirectories(request.out);
  nlohmann::json j;
  j["table"] = t.name;
  j["paper_label"] = t.label;
  j["title"] = t.title;
  j["mode"] = ReconstructionModeName(run.mode);
  j["columns"] = nlohmann::json::array();
  for (const PaperTableColumn& c : t.columns) {
    j["columns"].push_back({{"benchmark", c.benchmark}, {"group", c.group}, {"header", c.header}, {"value", c.value}});
  }
  auto numbers = [](const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x));
    return a;
  };
  j["rows"] = nlohmann::json::array();
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    nlohmann::json values = nlohmann::json::array();
    for (const PaperTableCell& c : run.values[r])
      values.push_back(c.present ? nlohmann::json(c.value) : nlohmann::json(nullptr));
    const bool full = run.mode == ReconstructionMode::kFull && !t.rows[r].paper_full.empty();
    j["rows"].push_back({{"name", t.rows[r].name},
                         {"folder", RowFolder(t, t.rows[r])},
                         {"overrides", t.rows[r].overrides},
                         {"values", values},
                         {"paper", numbers(full ? t.rows[r].paper_full : t.rows[r].paper)}});
  }
  j["skipped"] = run.skipped;
  WriteFileAtomic(request.out + "/table.json", j.dump(2) + "\n");
  WriteFileAtomic(request.out + "/table.md", PaperTableMarkdown(run));
  return run;
}

std::string PaperTableMarkdown(const PaperTableRun& run) {
  const PaperTable& t = run.table;
  std::ostringstream md;
  md << "## " << t.title << " (R^3 paper, " << t.label << "), mode " << ReconstructionModeName(run.mode) << "\n\n|  |";
  for (const PaperTableColumn& c : t.columns) md << " " << c.group << " " << c.header << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < t.columns.size(); ++k) md << "---:|";
  md << "\n";
  std::set<std::string> skipped;
  for (const std::string& s : run.skipped) skipped.insert(s.substr(0, s.find(':')));
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const PaperTableRow& row = t.rows[r];
    md << "| this run" << (t.rows.size() > 1 ? ": " + row.name : "") << " |";
    for (std::size_t k = 0; k < t.columns.size(); ++k) {
      md << " " << (skipped.count(t.columns[k].benchmark) ? "skipped" : Cell(run.values[r][k], t.columns[k].decimals))
         << " |";
    }
    const bool full = run.mode == ReconstructionMode::kFull && !row.paper_full.empty();
    const std::vector<double>& paper = full ? row.paper_full : row.paper;
    md << "\n| paper: " << row.name << (t.rows.size() == 1 ? (full ? " (full context)" : " (streaming)") : "") << " |";
    for (std::size_t k = 0; k < t.columns.size(); ++k) {
      md << " " << (k < paper.size() && !std::isnan(paper[k]) ? FormatFixed(paper[k], t.columns[k].decimals) : "--")
         << " |";
    }
    md << "\n";
  }
  if (!run.skipped.empty()) {
    md << "\nSkipped (data absent):\n";
    for (const std::string& s : run.skipped) md << "- " << s << "\n";
  }
  return md.str();
}

}  // namespace rrr
