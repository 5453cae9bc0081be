// The sweep's outputs: JSON {"rows": [...], "summary": [...], "options": {...}} and CSV rows.
//
// Row keys: input, dataset, spec (as requested), model (resolved), budget, status
// ("ok"|"skipped"|"failed"), error (when not ok), bytes, payload_bytes, rmse, rmse_sa, ssim,
// encode_s, decode_s, lookup_ns (units in eval/sweep.h), fit {method, termination}; with
// restarts also restarts, rmse_min, rmse_q1, rmse_median, rmse_q3, rmse_max. Measured values
// of a row that is not ok are null.
// Summary keys: dataset ("all" or a data set), model (the requested spec), budget, inputs,
// skipped, failed, and the geometric means bytes, payload_bytes, rmse, rmse_sa, ssim,
// encode_s, decode_s, lookup_ns (+ rmse_min..rmse_max); null where no row was ok.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "eval/summary.h"
#include "eval/sweep.h"

namespace sphc::eval {

nlohmann::json row_to_json(const SweepRow& row);
nlohmann::json summary_to_json(const SummaryPoint& point);
nlohmann::json sweep_to_json(const std::vector<SweepRow>& rows, const std::vector<SummaryPoint>& summary,
                             const SweepOptions& options);

// One header line and one line per row; the columns are the JSON row keys (fit as fit_method,
// fit_termination), empty cells for null values, RFC 4180 quoting.
std::string rows_to_csv(const std::vector<SweepRow>& rows);

// Reads the rows of an earlier sweep's JSON (the keys above; unknown keys are ignored so that
// older and newer reports compare; input, spec or model, budget, and for ok rows rmse and ssim
// are required). Errors name the row and the key.
Result<std::vector<SweepRow>> rows_from_json(const nlohmann::json& report);

}  // namespace sphc::eval
