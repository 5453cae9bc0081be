#include "eval/auto_select.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>

#include "image/downsample.h"
#include "model/registry.h"
#include "target/target.h"

namespace sphc::eval {
namespace {

std::string format_metrics(const Metrics& m) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "rmse %.4g ssim %.4f", m.rmse, m.ssim);
  return buf;
}

std::string describe_target(const SelectionTarget& t) {
  std::string s;
  char buf[64];
  if (t.max_rmse) {
    std::snprintf(buf, sizeof buf, "rmse <= %.4g", *t.max_rmse);
    s += buf;
  }
  if (t.min_ssim) {
    std::snprintf(buf, sizeof buf, "%sssim >= %.4g", s.empty() ? "" : " and ", *t.min_ssim);
    s += buf;
  }
  return s;
}

struct Fit {
  size_t bytes = 0;
  bool meets = false;
  std::shared_ptr<EncodeResult> result;
};

std::string format_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The coarse copies of the input, halved on demand (image/downsample.h).
class ScreenCopies {
 public:
  explicit ScreenCopies(const SphericalImage& image) : full_(image) {}

  // The coarsest copy that keeps kScreenTexelsPerByte texels per byte of `budget`; null when
  // not even one halving keeps that many (the full image is then the cheapest honest fit).
  const SphericalImage* for_budget(size_t budget) {
    const size_t needed = kScreenTexelsPerByte * budget;
    const SphericalImage* chosen = nullptr;
    for (size_t level = 0;; ++level) {
      if (level == copies_.size()) {
        const SphericalImage& finer = level == 0 ? full_ : copies_.back();
        if (finer.pixel_count() / 4 < needed) break;
        auto half = halve_resolution(finer);
        if (!half) break;
        copies_.push_back(std::move(*half));
      }
      if (copies_[level].pixel_count() < needed) break;
      chosen = &copies_[level];
    }
    return chosen;
  }

  size_t full_texels() const { return full_.pixel_count(); }

 private:
  const SphericalImage& full_;
  std::deque<SphericalImage> copies_;  // stable addresses; copies_[k] is 2^(k+1) times coarser per axis
};

// A fit on a coarse copy: its RMSE and whether it bounds the full fit's RMSE from below.
struct Screen {
  double rmse = 0;
  size_t bytes = 0;
  bool bounds = false;  // the configuration is the one the full input gets
  std::string copy;     // "256x128 (1/16 of the texels)"
  std::string model;    // resolved spec on the copy
  double lower_bound() const { return (1 - kScreenMargin) * rmse; }
};

// The search state of one candidate spec.
class CandidateSearch {
 public:
  CandidateSearch(const SphericalImage& image, const SelectionOptions& options, std::string candidate)
      : image_(image), options_(options), spec_(std::move(candidate)), context_(options.context) {
    const size_t at = spec_.rfind('@');
    if (at != std::string::npos) {
      if (auto p = format::precision_from_string(spec_.substr(at + 1))) {
        context_.precision = *p;
        model_spec_ = spec_.substr(0, at);
        return;
      }
    }
    model_spec_ = spec_;
  }

  const std::string& spec() const { return spec_; }
  int fits() const { return fits_; }

  // The blob size of the configuration the candidate builds for `budget` (> 0), without a fit.
  Result<size_t> blob_size_at(size_t budget) const {
    ModelContext context = context_;
    context.budget = budget;
    context.channels = image_.channels();
    auto model = Registry::instance().create(model_spec_, context);
    if (!model.ok()) return model.status();
    return model_blob_size(*model.value());
  }

  // The smallest budget at which the candidate builds at all (bisection on the monotone
  // "builds within budget"), or an error when it does not build within `ceiling`.
  Result<size_t> smallest_budget(size_t ceiling) const {
    auto at_ceiling = blob_size_at(ceiling);
    if (!at_ceiling.ok()) return at_ceiling.status();
    size_t fails = 0, builds = ceiling;  // budget 0 means "no budget" to a model: never probed
    while (builds - fails > 1) {
      const size_t mid = fails + (builds - fails) / 2;
      if (blob_size_at(mid).ok()) builds = mid;
      else fails = mid;
    }
    return builds;
  }

  // Fits on `copy` at `budget` (see "Screening" in auto_select.h).
  Result<Screen> screen_at(size_t budget, const SphericalImage& copy, size_t full_texels) {
    ModelContext context = context_;
    context.budget = budget;
    context.channels = image_.channels();
    auto unfitted = Registry::instance().create(model_spec_, context);
    if (!unfitted.ok()) return unfitted.status();
    EncodeOptions encode;
    encode.spec = model_spec_;
    encode.context = context_;
    encode.context.budget = budget;
    encode.fit = options_.fit;
    encode.measure = true;
    auto result = encode_image(copy, encode);
    ++screen_fits_;
    if (!result.ok()) return result.status();
    Screen sc;
    sc.rmse = result->metrics.rmse;
    sc.bytes = result->blob.size();
    sc.model = result->spec;
    sc.bounds = result->spec == unfitted.value()->spec();
    char buf[96];
    std::snprintf(buf, sizeof buf, "%dx%d%s (1/%zu of the texels)", copy.width(), copy.height(),
                  copy.geometry() == ImageGeometry::kCube ? "x6" : "", full_texels / std::max<size_t>(1, copy.pixel_count()));
    sc.copy = buf;
    screen_rmse_ = sc.rmse;
    explain(spec_ + " screened at budget " + std::to_string(budget) + " on a " + sc.copy + " copy: " + sc.model + ", " +
            std::to_string(sc.bytes) + " bytes, rmse " + format_g(sc.rmse) +
            (sc.bounds ? ", full-size rmse >= " + format_g(sc.lower_bound())
                       : ", no bound (the configuration depends on the input's resolution: " + unfitted.value()->spec() + " before the fit)"));
    return sc;
  }
  int screen_fits() const { return screen_fits_; }
  bool quantized() const { return context_.precision == Precision::kQuantized; }
  const std::optional<double>& screen_rmse() const { return screen_rmse_; }

  Result<Fit> fit_at(size_t budget) {
    EncodeOptions encode;
    encode.spec = model_spec_;
    encode.context = context_;
    encode.context.budget = budget;
    encode.fit = options_.fit;
    encode.measure = true;  // metrics of the decoded blob, what the user gets
    auto result = encode_image(image_, encode);
    ++fits_;
    if (!result.ok()) return result.status();
    Fit f;
    f.bytes = result->blob.size();
    f.result = std::make_shared<EncodeResult>(std::move(result.value()));
    const Metrics& m = f.result->metrics;
    f.meets = (!options_.target.max_rmse || m.rmse <= *options_.target.max_rmse) &&
              (!options_.target.min_ssim || m.ssim >= *options_.target.min_ssim);
    explain(spec_ + " at budget " + std::to_string(budget) + ": " + f.result->spec + ", " + std::to_string(f.bytes) +
            " bytes, " + format_metrics(m) + (options_.target.has_error_target() ? (f.meets ? " (meets)" : " (misses)") : ""));
    return f;
  }

  void explain(const std::string& message) const {
    if (options_.explain) options_.explain(message);
  }

 private:
  const SphericalImage& image_;
  const SelectionOptions& options_;
  std::string spec_;        // as given, with its @precision suffix
  std::string model_spec_;  // without it
  ModelContext context_;    // the options' context with the candidate's precision
  int fits_ = 0;
  int screen_fits_ = 0;
  std::optional<double> screen_rmse_;
};

CandidateReport report_of(const std::string& candidate, CandidateOutcome outcome, const Fit* fit, int fits,
                          std::string reason, const CandidateSearch* search = nullptr) {
  CandidateReport r;
  r.candidate = candidate;
  r.outcome = outcome;
  r.fits = fits;
  r.reason = std::move(reason);
  if (search) {
    r.screen_fits = search->screen_fits();
    r.screen_rmse = search->screen_rmse();
  }
  if (fit && fit->result) {
    r.model = fit->result->spec;
    r.bytes = fit->bytes;
    r.metrics = fit->result->metrics;
  }
  return r;
}

int outcome_rank(CandidateOutcome o) {
  switch (o) {
    case CandidateOutcome::kMeets:
    case CandidateOutcome::kWithinCeiling: return 0;
    case CandidateOutcome::kMisses: return 1;
    case CandidateOutcome::kCannotWin: return 2;
    case CandidateOutcome::kFailed: return 3;
  }
  return 3;
}

}  // namespace

const char* to_string(CandidateOutcome outcome) {
  switch (outcome) {
    case CandidateOutcome::kMeets: return "meets target";
    case CandidateOutcome::kMisses: return "misses target";
    case CandidateOutcome::kCannotWin: return "cannot win";
    case CandidateOutcome::kFailed: return "failed";
    case CandidateOutcome::kWithinCeiling: return "within max bytes";
  }
  return "failed";
}

double input_rms(const SphericalImage& image, Domain domain) {
  const Target target(image, domain);
  double sum = 0;
  for (size_t s = 0; s < target.size(); ++s) {
    const float* v = target.value(s);
    for (int c = 0; c < target.channels(); ++c) sum += double(v[c]) * v[c];
  }
  const double n = static_cast<double>(target.size()) * target.channels();
  return n > 0 ? std::sqrt(sum / n) : 0;
}

std::vector<std::string> default_candidates(Domain domain) {
  std::vector<std::string> out;
  for (const ModelFamily& family : Registry::instance().families()) {
    if (std::find(family.domains.begin(), family.domains.end(), domain) == family.domains.end()) continue;
    out.push_back(family.name);
    if (family.quantized) {
      // Quantized forms win at equal bytes; a family with a map choice tries each map (the
      // input's own geometry, e.g. polar for an equirect, avoids resampling altogether).
      const auto map = std::find_if(family.params.begin(), family.params.end(), [](const ParamInfo& p) { return p.key == "map"; });
      if (map == family.params.end()) out.push_back(family.name + "@q");
      else for (const std::string& m : map->choices) out.push_back(family.name + ":map=" + m + "@q");
    }
    for (const ParamInfo& p : family.params) {
      const bool has_lsq = std::find(p.choices.begin(), p.choices.end(), "lsq") != p.choices.end();
      if (p.key == "fit" && has_lsq && p.default_value != "lsq") out.push_back(family.name + ":fit=lsq");
    }
  }
  return out;
}

Result<Selection> select_model(const SphericalImage& image, const SelectionOptions& options) {
  Selection selection;
  selection.target = options.target;
  const size_t raw_bytes = image.pixel_count() * static_cast<size_t>(image.channels()) * sizeof(float);
  const size_t ceiling = options.target.max_bytes ? options.target.max_bytes : raw_bytes;
  selection.target.max_bytes = ceiling;
  const bool lowest_error = !options.target.has_error_target();
  selection.mode = lowest_error ? "lowest rmse within max bytes" : "smallest meeting target";
  const std::vector<std::string> candidates =
      options.candidates.empty() ? default_candidates(options.context.domain) : options.candidates;
  if (candidates.empty()) return Status::Invalid("auto-selection: no candidate model for this domain");
  auto explain = [&](const std::string& m) {
    if (options.explain) options.explain(m);
  };

  // Step 1: each candidate's smallest blob, without fitting; the search goes smallest first.
  struct Entry {
    std::unique_ptr<CandidateSearch> search;
    size_t smallest_budget = 0, smallest_bytes = 0;
    std::optional<Screen> screen;  // lowest-error mode: the screen at the ceiling
    std::optional<double> bound;   // its lower bound of the full fit's RMSE, when it is one
    std::optional<double> order;   // target mode: its screened RMSE at the reference budget
  };
  std::vector<Entry> entries;
  for (const std::string& spec : candidates) {
    auto search = std::make_unique<CandidateSearch>(image, options, spec);
    auto budget = search->smallest_budget(ceiling);
    if (!budget.ok()) {
      explain(spec + ": skipped, it does not build within " + std::to_string(ceiling) + " bytes: " + budget.status().message());
      selection.ranking.push_back(
          report_of(spec, CandidateOutcome::kCannotWin, nullptr, 0, "does not build within " + std::to_string(ceiling) + " bytes"));
      continue;
    }
    Entry e;
    e.smallest_budget = budget.value();
    e.smallest_bytes = search->blob_size_at(e.smallest_budget).value();
    e.search = std::move(search);
    entries.push_back(std::move(e));
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return a.smallest_bytes < b.smallest_bytes; });
  ScreenCopies copies(image);
  const bool screening = !options.exhaustive;

  // Lowest-error mode: screen every candidate at the ceiling, then fit in order of the bound, so
  // the best candidates are fitted first and the bound of the rest is compared with them.
  if (lowest_error && screening) {
    if (const SphericalImage* copy = copies.for_budget(ceiling)) {
      for (Entry& e : entries) {
        if (e.smallest_bytes > ceiling) continue;
        auto sc = e.search->screen_at(ceiling, *copy, copies.full_texels());
        if (sc.ok() && sc->bounds) e.bound = sc->lower_bound();
        if (sc.ok()) e.screen = sc.value();
      }
      std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        return a.bound.value_or(0) < b.bound.value_or(0);
      });
    } else {
      explain("no screening: the input has fewer than " + std::to_string(4 * kScreenTexelsPerByte * ceiling) +
              " texels (a copy at half the resolution needs " + std::to_string(kScreenTexelsPerByte) + " per byte of " +
              std::to_string(ceiling) + ")");
    }
  }

  // Target mode: search the candidates in order of their screened RMSE at the largest budget a
  // copy allows, so that a strong candidate meets the target early and its size caps the search
  // of the rest (smallest-first would gallop weak candidates up to the ceiling first). The order
  // changes the work, not the pick (the smallest meeting blob over all candidates).
  if (!lowest_error && screening && options.target.max_rmse) {
    const size_t reference = std::min(ceiling, copies.full_texels() / (4 * kScreenTexelsPerByte));
    if (const SphericalImage* copy = reference > 0 ? copies.for_budget(reference) : nullptr) {
      for (Entry& e : entries) {
        if (e.smallest_bytes > reference) continue;
        auto sc = e.search->screen_at(reference, *copy, copies.full_texels());
        if (sc.ok()) e.order = sc->rmse;
      }
      std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        if (a.order.has_value() != b.order.has_value()) return a.order.has_value();
        return a.order && *a.order < *b.order;
      });
      explain("searching the candidates in order of their screened rmse at " + std::to_string(reference) + " bytes");
    }
  }

  std::optional<Fit> best;
  std::string best_candidate;
  auto better = [&](const Fit& f) {
    if (!best) return true;
    if (lowest_error) {
      const double a = f.result->metrics.rmse, b = best->result->metrics.rmse;
      return a < b || (a == b && f.bytes < best->bytes);
    }
    return f.bytes < best->bytes || (f.bytes == best->bytes && f.result->metrics.rmse < best->result->metrics.rmse);
  };

  for (Entry& e : entries) {
    CandidateSearch& s = *e.search;
    const size_t upper = !lowest_error && best ? std::min(ceiling, best->bytes) : ceiling;
    if (e.smallest_bytes > upper) {
      explain(s.spec() + ": skipped, its smallest blob (" + std::to_string(e.smallest_bytes) + " bytes) is larger than " +
              (best && upper == best->bytes ? "the best blob so far (" + best_candidate + ", " : "the ceiling (") +
              std::to_string(upper) + " bytes)");
      selection.ranking.push_back(report_of(s.spec(), CandidateOutcome::kCannotWin, nullptr, 0,
                                            "smallest blob " + std::to_string(e.smallest_bytes) + " bytes > " +
                                                std::to_string(upper)));
      continue;
    }
    if (lowest_error) {
      if (e.bound && best && *e.bound > best->result->metrics.rmse) {
        const std::string why = "screened rmse " + format_g(e.screen->rmse) + " on a " + e.screen->copy +
                                " copy at " + std::to_string(ceiling) + " bytes: full-size rmse >= " + format_g(*e.bound) +
                                " > " + format_g(best->result->metrics.rmse) + " of " + best_candidate;
        explain(s.spec() + ": skipped, " + why);
        selection.ranking.push_back(report_of(s.spec(), CandidateOutcome::kCannotWin, nullptr, 0, why, &s));
        continue;
      }
      auto f = s.fit_at(ceiling);
      if (!f.ok()) {
        selection.ranking.push_back(report_of(s.spec(), CandidateOutcome::kFailed, nullptr, s.fits(), f.status().message()));
        continue;
      }
      selection.ranking.push_back(report_of(s.spec(), CandidateOutcome::kWithinCeiling, &f.value(), s.fits(), "", &s));
      if (better(f.value())) {
        best = f.value();
        best_candidate = s.spec();
      }
      continue;
    }
    // Step 2: gallop from the smallest blob by doubling budgets up to `upper`, on coarse copies
    // first while their bound misses the target (no full fit there), then in full.
    size_t budget = e.smallest_budget, missed_budget = 0, missed_bytes = 0;
    std::optional<Fit> met, last;
    std::string failure;
    if (screening && options.target.max_rmse) {
      const double target = *options.target.max_rmse;
      bool screened_out = false;
      std::optional<Screen> last_screen;
      while (const SphericalImage* copy = copies.for_budget(budget)) {
        auto sc = s.screen_at(budget, *copy, copies.full_texels());
        if (!sc.ok() || !sc->bounds || sc->lower_bound() <= target) break;
        last_screen = sc.value();
        // A missed budget whose blob size is unknown before the fit (quantized): the bisection
        // below then fits rather than compares sizes.
        missed_budget = budget;
        missed_bytes = 0;
        if (budget >= upper) {
          screened_out = true;
          break;
        }
        budget = std::min(upper, budget * 2);
      }
      if (screened_out) {
        const std::string why = "screened rmse " + format_g(last_screen->rmse) + " on a " + last_screen->copy + " copy at " +
                                std::to_string(upper) + " bytes: full-size rmse >= " + format_g(last_screen->lower_bound()) +
                                " > target " + format_g(target);
        explain(s.spec() + ": skipped, " + why);
        selection.ranking.push_back(report_of(s.spec(), CandidateOutcome::kCannotWin, nullptr, 0, why, &s));
        continue;
      }
    }
    while (true) {
      auto f = s.fit_at(budget);
      if (!f.ok()) {
        // A budget the configuration builds for but the fit cannot meet (a quantized payload
        // that does not fit so few bytes) is a miss; larger budgets may still work.
        failure = f.status().message();
        explain(s.spec() + " at budget " + std::to_string(budget) + ": failed: " + failure);
        missed_budget = budget;
        missed_bytes = 0;
        if (budget >= upper) break;
        budget = std::min(upper, budget * 2);
        continue;
      }
      failure.clear();
      last = f.value();
      if (f->meets) {
        met = f.value();
        break;
      }
      missed_budget = budget;
      missed_bytes = f->bytes;
      if (budget >= upper) break;
      budget = std::min(upper, budget * 2);
    }
    if (!met) {
      if (!last) {
        selection.ranking.push_back(report_of(s.spec(), CandidateOutcome::kFailed, last ? &*last : nullptr, s.fits(), failure));
      } else {
        explain(s.spec() + ": misses the target up to " + std::to_string(upper) + " bytes");
        selection.ranking.push_back(report_of(s.spec(), CandidateOutcome::kMisses, &*last, s.fits(),
                                              "misses the target up to " + std::to_string(upper) + " bytes", &s));
      }
      continue;
    }
    // Step 3: bisection between the budget that missed and the blob that met.
    while (missed_budget > 0) {
      const size_t lo = missed_budget, hi = met->bytes;
      if (hi <= lo + std::max<size_t>(1, static_cast<size_t>(options.size_tolerance * static_cast<double>(lo)))) break;
      const size_t mid = lo + (hi - lo) / 2;
      auto size = s.blob_size_at(mid);
      // A quantized blob's size is known only after the fit (its configuration at `mid` may be
      // the one that missed, coded with a finer step): no shortcut for it.
      if (!s.quantized() && size.ok() && size.value() <= missed_bytes) {
        missed_budget = mid;  // the configuration that missed, or a smaller one: no fit needed
        continue;
      }
      auto f = s.fit_at(mid);
      if (!f.ok()) break;  // keep the bracket found so far
      if (f->meets) met = f.value();
      else {
        missed_budget = mid;
        missed_bytes = f->bytes;
      }
    }
    explain(s.spec() + ": meets the target at " + std::to_string(met->bytes) + " bytes (" + met->result->spec + ")");
    selection.ranking.push_back(report_of(s.spec(), CandidateOutcome::kMeets, &*met, s.fits(), "", &s));
    if (better(*met)) {
      best = met;
      best_candidate = s.spec();
    }
  }
  for (const Entry& e : entries) {
    selection.fits += e.search->fits();
    selection.screen_fits += e.search->screen_fits();
  }

  std::stable_sort(selection.ranking.begin(), selection.ranking.end(), [&](const CandidateReport& a, const CandidateReport& b) {
    if (outcome_rank(a.outcome) != outcome_rank(b.outcome)) return outcome_rank(a.outcome) < outcome_rank(b.outcome);
    if (outcome_rank(a.outcome) != 0) return false;
    if (lowest_error) return a.metrics.rmse < b.metrics.rmse || (a.metrics.rmse == b.metrics.rmse && a.bytes < b.bytes);
    return a.bytes < b.bytes || (a.bytes == b.bytes && a.metrics.rmse < b.metrics.rmse);
  });
  if (!best) {
    std::string closest;
    for (const CandidateReport& r : selection.ranking) {
      if (r.model.empty()) continue;
      closest += (closest.empty() ? "" : "; ") + r.model + " (" + std::to_string(r.bytes) + " bytes) " + format_metrics(r.metrics);
    }
    return Status::Invalid("no candidate model " + (lowest_error ? std::string("fits") : "meets " + describe_target(options.target)) +
                           " within " + std::to_string(ceiling) + " bytes" +
                           (closest.empty() ? std::string() : "; the closest: " + closest));
  }
  selection.chosen_candidate = best_candidate;
  selection.chosen = std::move(*best->result);
  return selection;
}

}  // namespace sphc::eval
