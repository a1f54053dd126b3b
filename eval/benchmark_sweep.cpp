// eval/benchmark_sweep: one benchmark over a list of option values (see the header).
#include "eval/benchmark_sweep.h"

#include <algorithm>
#include <cctype>
#include <sstream>

#include <nlohmann/json.hpp>

#include "eval/benchmark_common.h"
#include "eval/benchmark_registry.h"
#include "eval/paper_tables.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/log.h"

namespace rrr {

namespace {

// The run's folder under OUT: "option=value" with every character that is not a letter, digit,
// '.', '=', '_' or '-' replaced by '_'.
std::string FolderName(const std::string& option, const std::string& value) {
  std::string s = option + "=" + value;
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '=' && c != '_' && c != '-') c = '_';
  }
  return s;
}

}  // namespace

std::vector<SummaryValue> BenchmarkSummary(const std::string& benchmark, const std::string& results_json_text) {
  return BenchmarkFamilyOf(benchmark).summary(benchmark, results_json_text);
}

SweepSpec ParseSweep(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("argument", "--sweep", "'" + text + "' is not option=v1,v2,...",
                     "e.g. reconstruct.stream.aggregation.top_k=1,5,10,0");
  }
  SweepSpec s;
  s.option = text.substr(0, eq);
  std::stringstream in(text.substr(eq + 1));
  for (std::string v; std::getline(in, v, ',');) {
    if (v.empty())
      throw InputError("argument", "--sweep", "an empty value in '" + text + "'", "comma-separated values");
    if (v.find('[') != std::string::npos) {
      throw InputError("argument", "--sweep", "list values cannot be swept ('" + v + "')", "scalar values");
    }
    s.values.push_back(v);
  }
  if (s.values.empty()) throw InputError("argument", "--sweep", "no values in '" + text + "'", "option=v1,v2,...");
  return s;
}

std::vector<SweepRow> RunBenchmarkSweep(const BenchmarkRunRequest& request, const SweepSpec& sweep) {
  if (request.plan_only) throw InputError("argument", "--sweep", "given with --plan-only", "one of the two");
  std::vector<SweepRow> rows;
  for (const std::string& value : sweep.values) {
    BenchmarkRunRequest r = request;
    r.out = request.out + "/" + FolderName(sweep.option, value);
    r.overrides.push_back(sweep.option + "=" + value);
    if (!request.predictions.empty()) r.predictions = request.predictions + "/" + FolderName(sweep.option, value);
    RRR_LOG(kInfo) << "sweep " << sweep.option << " = " << value << " into " << r.out;
    RunBenchmarkRequest(r);
    rows.push_back({value, r.out, BenchmarkSummary(request.benchmark, ReadFileToString(r.out + "/results.json"))});
  }
  CreateDirectories(request.out);
  nlohmann::json j;
  j["benchmark"] = request.benchmark;
  j["option"] = sweep.option;
  j["rows"] = nlohmann::json::array();
  for (const SweepRow& row : rows) {
    nlohmann::json values = nlohmann::json::object();
    for (const SummaryValue& v : row.summary)
      values[v.header] = v.present ? nlohmann::json(v.value) : nlohmann::json(nullptr);
    j["rows"].push_back({{"value", row.value}, {"out", row.out_dir}, {"metrics", values}});
  }
  WriteFileAtomic(request.out + "/sweep.json", j.dump(2) + "\n");
  WriteFileAtomic(request.out + "/sweep.md", SweepMarkdown(request.benchmark, sweep, rows));
  return rows;
}

std::string SweepMarkdown(const std::string& benchmark, const SweepSpec& sweep, const std::vector<SweepRow>& rows) {
  std::ostringstream md;
  md << "## " << benchmark << ": sweep of " << sweep.option << "\n\n| " << sweep.option << " |";
  const std::vector<SummaryValue> headers = rows.empty() ? std::vector<SummaryValue>{} : rows[0].summary;
  for (const SummaryValue& h : headers) md << " " << h.header << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < headers.size(); ++k) md << "---:|";
  md << "\n";
  for (const SweepRow& row : rows) {
    md << "| " << row.value << " |";
    for (const SummaryValue& v : row.summary)
      md << " " << (v.present ? FormatFixed(v.value, v.decimals) : "n/a") << " |";
    md << "\n";
  }
  return md.str();
}

}  // namespace rrr
