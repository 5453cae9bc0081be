#include "eval/report.h"

#include <cmath>
#include <sstream>

namespace sphc::eval {
namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string csv_cell(const nlohmann::json& v) {
  if (v.is_null()) return "";
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string quoted = "\"";
  for (const char c : s) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

const char* const kRestartKeys[] = {"rmse_min", "rmse_q1", "rmse_median", "rmse_q3", "rmse_max"};

}  // namespace

nlohmann::json row_to_json(const SweepRow& row) {
  nlohmann::json j;
  j["input"] = row.input;
  j["dataset"] = row.dataset;
  j["spec"] = row.spec;
  j["model"] = row.status == RowStatus::kOk ? nlohmann::json(row.model) : nlohmann::json(nullptr);
  j["budget"] = row.budget;
  j["status"] = to_string(row.status);
  if (row.status != RowStatus::kOk) j["error"] = row.error;
  const bool ok = row.status == RowStatus::kOk;
  auto put = [&](const char* key, double v) { j[key] = ok ? number_or_null(v) : nlohmann::json(nullptr); };
  if (ok) {
    j["bytes"] = row.bytes;
    j["payload_bytes"] = row.payload_bytes;
  } else {
    j["bytes"] = nullptr;
    j["payload_bytes"] = nullptr;
  }
  put("rmse", row.rmse);
  put("rmse_sa", row.rmse_sa);
  put("ssim", row.ssim);
  put("encode_s", row.encode_s);
  put("decode_s", row.decode_s);
  put("lookup_ns", row.lookup_ns);
  if (ok) j["fit"] = {{"method", row.fit_method}, {"termination", row.fit_termination}};
  if (row.restarts) {
    j["restarts"] = row.restarts->count;
    const FiveNumbers& r = row.restarts->rmse;
    const double values[] = {r.min, r.q1, r.median, r.q3, r.max};
    for (int k = 0; k < 5; ++k) j[kRestartKeys[k]] = number_or_null(values[k]);
  }
  return j;
}

nlohmann::json summary_to_json(const SummaryPoint& p) {
  nlohmann::json j;
  j["dataset"] = p.dataset;
  j["model"] = p.spec;
  j["budget"] = p.budget;
  j["inputs"] = p.inputs;
  j["skipped"] = p.skipped;
  j["failed"] = p.failed;
  j["bytes"] = number_or_null(p.bytes);
  j["payload_bytes"] = number_or_null(p.payload_bytes);
  j["rmse"] = number_or_null(p.rmse);
  j["rmse_sa"] = number_or_null(p.rmse_sa);
  j["ssim"] = number_or_null(p.ssim);
  j["encode_s"] = number_or_null(p.encode_s);
  j["decode_s"] = number_or_null(p.decode_s);
  j["lookup_ns"] = number_or_null(p.lookup_ns);
  if (p.has_restarts) {
    const FiveNumbers& r = p.restart_rmse;
    const double values[] = {r.min, r.q1, r.median, r.q3, r.max};
    for (int k = 0; k < 5; ++k) j[kRestartKeys[k]] = number_or_null(values[k]);
  }
  return j;
}

nlohmann::json sweep_to_json(const std::vector<SweepRow>& rows, const std::vector<SummaryPoint>& summary,
                             const SweepOptions& options) {
  nlohmann::json j;
  j["rows"] = nlohmann::json::array();
  for (const SweepRow& r : rows) j["rows"].push_back(row_to_json(r));
  j["summary"] = nlohmann::json::array();
  for (const SummaryPoint& p : summary) j["summary"].push_back(summary_to_json(p));
  j["options"] = {{"models", options.specs},
                  {"budgets", options.budgets},
                  {"domain", std::string(to_string(options.domain))},
                  {"precision", std::string(format::to_string(options.precision))},
                  {"restarts", options.restarts},
                  {"lookup_directions", options.lookup_directions}};
  return j;
}

std::string rows_to_csv(const std::vector<SweepRow>& rows) {
  std::vector<std::string> columns = {"input", "dataset", "spec", "model", "budget", "status", "error",
                                      "bytes", "payload_bytes", "rmse", "rmse_sa", "ssim", "encode_s",
                                      "decode_s", "lookup_ns", "fit_method", "fit_termination"};
  bool restarts = false;
  for (const SweepRow& r : rows) restarts = restarts || r.restarts.has_value();
  if (restarts) {
    columns.push_back("restarts");
    for (const char* k : kRestartKeys) columns.push_back(k);
  }
  std::ostringstream out;
  for (size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << columns[c];
  out << "\n";
  for (const SweepRow& r : rows) {
    nlohmann::json j = row_to_json(r);
    if (j.contains("fit")) {
      j["fit_method"] = j["fit"]["method"];
      j["fit_termination"] = j["fit"]["termination"];
    }
    for (size_t c = 0; c < columns.size(); ++c) {
      out << (c ? "," : "") << (j.contains(columns[c]) ? csv_cell(j[columns[c]]) : "");
    }
    out << "\n";
  }
  return out.str();
}

Result<std::vector<SweepRow>> rows_from_json(const nlohmann::json& report) {
  if (!report.is_object() || !report.contains("rows") || !report["rows"].is_array()) {
    return Status::Invalid("not a sweep report: expected an object with a \"rows\" array");
  }
  std::vector<SweepRow> rows;
  size_t index = 0;
  for (const nlohmann::json& j : report["rows"]) {
    const std::string where = "row " + std::to_string(index++);
    if (!j.is_object()) return Status::Invalid(where + ": not an object");
    SweepRow r;
    auto text = [&](const char* key, std::string* out) -> Status {
      if (!j.contains(key) || !j[key].is_string()) return Status::Invalid(where + ": \"" + key + "\" must be a string");
      *out = j[key].get<std::string>();
      return Status::Ok();
    };
    SPHC_RETURN_IF_ERROR(text("input", &r.input));
    // "spec" is the requested model; reports that only have the resolved "model" key use it.
    if (j.contains("spec")) SPHC_RETURN_IF_ERROR(text("spec", &r.spec));
    if (j.contains("model") && j["model"].is_string()) r.model = j["model"].get<std::string>();
    if (r.spec.empty()) r.spec = r.model;
    if (r.spec.empty()) return Status::Invalid(where + ": needs \"spec\" or \"model\"");
    if (j.contains("dataset") && j["dataset"].is_string()) r.dataset = j["dataset"].get<std::string>();
    if (!j.contains("budget") || !j["budget"].is_number_unsigned()) {
      return Status::Invalid(where + ": \"budget\" must be a non-negative integer");
    }
    r.budget = j["budget"].get<size_t>();
    std::string status = "ok";
    if (j.contains("status")) SPHC_RETURN_IF_ERROR(text("status", &status));
    r.status = status == "ok"        ? RowStatus::kOk
               : status == "skipped" ? RowStatus::kSkipped
               : status == "timeout" ? RowStatus::kTimedOut
                                     : RowStatus::kFailed;
    if (j.contains("error") && j["error"].is_string()) r.error = j["error"].get<std::string>();
    if (r.status == RowStatus::kOk) {
      for (const auto& [key, field] : {std::pair<const char*, double*>{"rmse", &r.rmse}, {"ssim", &r.ssim}}) {
        if (!j.contains(key) || !j[key].is_number()) return Status::Invalid(where + ": \"" + key + "\" must be a number");
        *field = j[key].get<double>();
      }
      for (const auto& [key, field] : {std::pair<const char*, double*>{"rmse_sa", &r.rmse_sa}, {"encode_s", &r.encode_s},
                                       {"decode_s", &r.decode_s}, {"lookup_ns", &r.lookup_ns}}) {
        if (j.contains(key) && j[key].is_number()) *field = j[key].get<double>();
      }
      if (j.contains("bytes") && j["bytes"].is_number_unsigned()) r.bytes = j["bytes"].get<size_t>();
      if (j.contains("payload_bytes") && j["payload_bytes"].is_number_unsigned()) {
        r.payload_bytes = j["payload_bytes"].get<size_t>();
      }
      if (j.contains("fit") && j["fit"].is_object()) {
        r.fit_method = j["fit"].value("method", "");
        r.fit_termination = j["fit"].value("termination", "");
      }
      if (j.contains("restarts") && j["restarts"].is_number_integer() && j.contains("rmse_median")) {
        RestartStats stats;
        stats.count = j["restarts"].get<int>();
        double* values[] = {&stats.rmse.min, &stats.rmse.q1, &stats.rmse.median, &stats.rmse.q3, &stats.rmse.max};
        for (int k = 0; k < 5; ++k) {
          if (j.contains(kRestartKeys[k]) && j[kRestartKeys[k]].is_number()) *values[k] = j[kRestartKeys[k]].get<double>();
        }
        r.restarts = stats;
      }
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace sphc::eval
