// train/metrics_log: see metrics_log.h.
#include "train/metrics_log.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

// JSON has no NaN or infinity: non-finite values are written as null and read back as NaN.
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double ReadNumber(const nlohmann::json& object, const char* key, const std::string& path, long line) {
  if (!object.contains(key)) throw InputError(path, LineLocation(line), std::string("missing \"") + key + "\"");
  const nlohmann::json& v = object.at(key);
  if (v.is_null()) return std::nan("");
  if (!v.is_number()) throw InputError(path, LineLocation(line), std::string("\"") + key + "\" is not a number");
  return v.get<double>();
}

}  // namespace

std::string MetricsRecordToJson(const MetricsRecord& record) {
  nlohmann::json j;
  j["step"] = record.step;
  j["lr"] = Number(record.learning_rate);
  j["views_per_s"] = Number(record.views_per_second);
  j["rss_mb"] = Number(record.rss_mb);
  if (record.views > 0) j["views"] = record.views;
  if (!record.shapes.empty()) j["shapes"] = record.shapes;
  j["elapsed_s"] = Number(record.elapsed_seconds);
  j["grad_norm"] = Number(record.grad_norm);
  nlohmann::json losses = nlohmann::json::object();
  for (const auto& [name, value] : record.losses) losses[name] = Number(value);
  j["losses"] = losses;
  return j.dump();
}

std::vector<MetricsRecord> ReadMetricsLog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the metrics log");
  std::vector<MetricsRecord> records;
  std::string text;
  long line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (in.eof()) break;  // no newline after it: a line still being written, or cut by a kill
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path, LineLocation(line), "not valid JSON", "one JSON object per line");
    }
    if (!j.is_object()) throw InputError(path, LineLocation(line), "not a JSON object");
    MetricsRecord r;
    const double step = ReadNumber(j, "step", path, line);
    if (!std::isfinite(step) || step < 0 || step != std::floor(step)) {
      throw InputError(path, LineLocation(line), "\"step\" is not a non-negative integer");
    }
    r.step = static_cast<int64_t>(step);
    r.learning_rate = ReadNumber(j, "lr", path, line);
    r.views_per_second = ReadNumber(j, "views_per_s", path, line);
    r.rss_mb = ReadNumber(j, "rss_mb", path, line);
    r.elapsed_seconds = ReadNumber(j, "elapsed_s", path, line);
    r.grad_norm = j.contains("grad_norm") ? ReadNumber(j, "grad_norm", path, line) : std::nan("");
    if (j.contains("views")) {
      const double views = ReadNumber(j, "views", path, line);
      if (!(views >= 0) || views != std::floor(views)) {
        throw InputError(path, LineLocation(line), "\"views\" is not a non-negative integer");
      }
      r.views = static_cast<int64_t>(views);
    }
    if (j.contains("shapes")) {
      if (!j["shapes"].is_array()) throw InputError(path, LineLocation(line), "\"shapes\" is not a list");
      for (const auto& shape : j["shapes"]) {
        if (!shape.is_string()) throw InputError(path, LineLocation(line), "\"shapes\" holds a non-string");
        r.shapes.push_back(shape.get<std::string>());
      }
    }
    if (!j.contains("losses") || !j["losses"].is_object()) {
      throw InputError(path, LineLocation(line), "missing \"losses\" object");
    }
    for (const auto& [name, value] : j["losses"].items()) {
      if (!value.is_number() && !value.is_null()) {
        throw InputError(path, LineLocation(line), "loss \"" + name + "\" is not a number");
      }
      r.losses[name] = value.is_null() ? std::nan("") : value.get<double>();
    }
    records.push_back(std::move(r));
  }
  return records;
}

MetricsLog::MetricsLog(std::string path, int64_t keep_up_to_step) : path_(std::move(path)) {
  std::string kept;
  if (keep_up_to_step >= 0 && std::filesystem::exists(path_)) {
    for (const MetricsRecord& r : ReadMetricsLog(path_)) {
      if (r.step <= keep_up_to_step) kept += MetricsRecordToJson(r) + "\n";
    }
  }
  WriteFileAtomic(path_, kept);
  file_ = std::fopen(path_.c_str(), "ab");
  if (file_ == nullptr) throw InputError(path_, "", "cannot open the metrics log for appending");
}

MetricsLog::~MetricsLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void MetricsLog::Append(const MetricsRecord& record) {
  const std::string line = MetricsRecordToJson(record) + "\n";
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0) {
    throw InputError(path_, "", "cannot write the metrics log");
  }
}

std::string ProgressLine(const MetricsRecord& record, int64_t total_steps, int64_t first_step) {
  char buffer[160];
  std::ostringstream out;
  out << "step " << record.step << "/" << total_steps;
  auto total = record.losses.find("total");
  if (total != record.losses.end()) {
    std::snprintf(buffer, sizeof(buffer), " | loss %.4f (", total->second);
    out << buffer;
    bool first = true;
    for (const auto& [name, value] : record.losses) {
      if (name == "total") continue;
      std::snprintf(buffer, sizeof(buffer), "%s%s %.4f", first ? "" : " ", name.c_str(), value);
      out << buffer;
      first = false;
    }
    out << ")";
  }
  std::snprintf(buffer, sizeof(buffer), " | lr %.2e | %.1f views/s | %.0f MB", record.learning_rate,
                record.views_per_second, record.rss_mb);
  out << buffer;
  if (record.step > first_step && record.elapsed_seconds > 0 && total_steps > record.step) {
    const double eta =
        record.elapsed_seconds / static_cast<double>(record.step - first_step) * (total_steps - record.step);
    std::snprintf(buffer, sizeof(buffer), " | eta %dm%02ds", static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
    out << buffer;
  }
  return out.str();
}

double PeakResidentMegabytes() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      double kb = 0;
      status >> kb;
      return kb / 1024.0;
    }
    std::string rest;
    std::getline(status, rest);
  }
  return 0.0;
}

}  // namespace rrr
