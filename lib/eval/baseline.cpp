#include "eval/baseline.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>

namespace sphc::eval {
namespace {

using Key = std::tuple<std::string, std::string, size_t>;
Key key_of(const SweepRow& r) { return {r.input, r.spec, r.budget}; }

std::string percent(double now, double old) {
  char buf[48];
  if (old == 0) std::snprintf(buf, sizeof buf, "%s", now == 0 ? "+0%" : "from 0");
  else std::snprintf(buf, sizeof buf, "%+.1f%%", 100.0 * (now - old) / std::abs(old));
  return buf;
}

std::string metric_change(const char* name, double old, double now) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s %.6g -> %.6g (%s)", name, old, now, percent(now, old).c_str());
  return buf;
}

}  // namespace

const char* to_string(Difference d) {
  switch (d) {
    case Difference::kWorse: return "worse";
    case Difference::kNoLongerOk: return "no longer ok";
    case Difference::kMissing: return "missing";
    case Difference::kBetter: return "better";
    case Difference::kNew: return "new";
    case Difference::kNowOk: return "now ok";
  }
  return "worse";
}

bool is_regression(Difference d) {
  return d == Difference::kWorse || d == Difference::kNoLongerOk;
}

bool BaselineComparison::regressed() const {
  for (const RowDifference& d : differences) {
    if (is_regression(d.kind)) return true;
  }
  return false;
}

BaselineComparison compare_with_baseline(const std::vector<SweepRow>& current, const std::vector<SweepRow>& baseline,
                                         double tolerance) {
  constexpr double kZeroSlack = 1e-12;
  std::map<Key, const SweepRow*> old_rows;
  for (const SweepRow& r : baseline) old_rows.emplace(key_of(r), &r);
  std::map<Key, bool> seen;
  BaselineComparison out;
  for (const SweepRow& now : current) {
    RowDifference d;
    d.input = now.input;
    d.spec = now.spec;
    d.budget = now.budget;
    d.rmse_new = now.rmse;
    d.ssim_new = now.ssim;
    const auto it = old_rows.find(key_of(now));
    if (it == old_rows.end()) {
      d.kind = Difference::kNew;
      d.detail = "not in the baseline";
      out.differences.push_back(d);
      continue;
    }
    seen[key_of(now)] = true;
    ++out.matched;
    const SweepRow& old = *it->second;
    d.rmse_old = old.rmse;
    d.ssim_old = old.ssim;
    const bool was_ok = old.status == RowStatus::kOk, is_ok = now.status == RowStatus::kOk;
    if (was_ok && !is_ok) {
      d.kind = Difference::kNoLongerOk;
      d.detail = std::string(to_string(now.status)) + ": " + now.error;
      out.differences.push_back(d);
      continue;
    }
    if (!was_ok) {
      if (is_ok) {
        d.kind = Difference::kNowOk;
        d.detail = std::string("was ") + to_string(old.status);
        out.differences.push_back(d);
      }
      continue;
    }
    const bool rmse_worse = now.rmse > old.rmse * (1 + tolerance) + kZeroSlack;
    const bool ssim_worse = now.ssim < old.ssim - tolerance * std::abs(old.ssim);
    const bool rmse_better = now.rmse < old.rmse * (1 - tolerance) - kZeroSlack;
    const bool ssim_better = now.ssim > old.ssim + tolerance * std::abs(old.ssim);
    if (!(rmse_worse || ssim_worse || rmse_better || ssim_better)) continue;
    d.kind = rmse_worse || ssim_worse ? Difference::kWorse : Difference::kBetter;
    d.detail = metric_change("rmse", old.rmse, now.rmse) + ", " + metric_change("ssim", old.ssim, now.ssim);
    out.differences.push_back(d);
  }
  for (const SweepRow& old : baseline) {
    if (seen.count(key_of(old)) || old.status != RowStatus::kOk) continue;
    RowDifference d;
    d.kind = Difference::kMissing;
    d.input = old.input;
    d.spec = old.spec;
    d.budget = old.budget;
    d.rmse_old = old.rmse;
    d.ssim_old = old.ssim;
    d.detail = "in the baseline, not in this sweep";
    out.differences.push_back(d);
  }
  return out;
}

}  // namespace sphc::eval
