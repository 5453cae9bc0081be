// Model spec strings: NAME[:key=value,key=value...], e.g. "cube:size=16" or
// "mix:kernel=vmf,lobes=16,fit=reduce-em". A family reads its keys through the typed getters;
// any key left unread is an error ("unknown parameter"), never silently ignored.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/status.h"

namespace sphc {

class ModelParams {
 public:
  static Result<ModelParams> parse(const std::string& spec);

  const std::string& name() const { return name_; }
  bool has(const std::string& key) const { return values_.count(key) != 0; }

  // Each getter marks the key used; a malformed or out-of-range value sets error().
  std::optional<long long> get_int(const std::string& key, long long min, long long max);
  std::optional<double> get_double(const std::string& key, double min, double max);
  std::optional<std::string> get_choice(const std::string& key, const std::vector<std::string>& choices);
  std::optional<bool> get_bool(const std::string& key);  // 0/1, true/false

  // The first parse error of a getter, or an error for keys no getter asked for.
  Status finish() const;

 private:
  std::string name_;
  std::map<std::string, std::string> values_;
  mutable std::set<std::string> used_;
  Status error_;
};

}  // namespace sphc
