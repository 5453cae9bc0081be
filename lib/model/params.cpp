#include "model/params.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace sphc {

Result<ModelParams> ModelParams::parse(const std::string& spec) {
  ModelParams p;
  const auto colon = spec.find(':');
  p.name_ = spec.substr(0, colon);
  if (p.name_.empty()) return Status::Invalid("model spec \"" + spec + "\" has no model name");
  if (colon == std::string::npos) return p;
  const std::string rest = spec.substr(colon + 1);
  size_t start = 0;
  while (start <= rest.size()) {
    const size_t comma = rest.find(',', start);
    const std::string item = rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto eq = item.find('=');
    if (item.empty() || eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      return Status::Invalid("model spec \"" + spec + "\": expected key=value, got \"" + item + "\"");
    }
    const std::string key = item.substr(0, eq);
    if (p.values_.count(key)) return Status::Invalid("model spec \"" + spec + "\": key \"" + key + "\" given twice");
    p.values_[key] = item.substr(eq + 1);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return p;
}

std::optional<long long> ModelParams::get_int(const std::string& key, long long min, long long max) {
  auto it = values_.find(key);
  if (it == values_.end()) return std::nullopt;
  used_.insert(key);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(it->second.c_str(), &end, 10);
  if (errno != 0 || end == it->second.c_str() || *end != '\0') {
    if (error_.ok()) error_ = Status::Invalid(name_ + ": " + key + "=" + it->second + " is not an integer");
    return std::nullopt;
  }
  if (v < min || v > max) {
    if (error_.ok()) {
      error_ = Status::Invalid(name_ + ": " + key + " = " + it->second + ". Violated constraint: " + std::to_string(min) +
                               " <= " + key + " <= " + std::to_string(max));
    }
    return std::nullopt;
  }
  return v;
}

std::optional<double> ModelParams::get_double(const std::string& key, double min, double max) {
  auto it = values_.find(key);
  if (it == values_.end()) return std::nullopt;
  used_.insert(key);
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0' || !std::isfinite(v)) {
    if (error_.ok()) error_ = Status::Invalid(name_ + ": " + key + "=" + it->second + " is not a finite number");
    return std::nullopt;
  }
  if (v < min || v > max) {
    if (error_.ok()) {
      error_ = Status::Invalid(name_ + ": " + key + " = " + it->second + ". Violated constraint: " + std::to_string(min) +
                               " <= " + key + " <= " + std::to_string(max));
    }
    return std::nullopt;
  }
  return v;
}

std::optional<std::string> ModelParams::get_choice(const std::string& key, const std::vector<std::string>& choices) {
  auto it = values_.find(key);
  if (it == values_.end()) return std::nullopt;
  used_.insert(key);
  for (const auto& c : choices) {
    if (c == it->second) return c;
  }
  if (error_.ok()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
    error_ = Status::Invalid(name_ + ": " + key + "=" + it->second + " is not one of " + list);
  }
  return std::nullopt;
}

std::optional<bool> ModelParams::get_bool(const std::string& key) {
  auto it = values_.find(key);
  if (it == values_.end()) return std::nullopt;
  used_.insert(key);
  if (it->second == "1" || it->second == "true") return true;
  if (it->second == "0" || it->second == "false") return false;
  if (error_.ok()) error_ = Status::Invalid(name_ + ": " + key + "=" + it->second + " is not 0 or 1");
  return std::nullopt;
}

Status ModelParams::finish() const {
  if (!error_.ok()) return error_;
  for (const auto& [key, value] : values_) {
    if (!used_.count(key)) return Status::Invalid(name_ + ": unknown parameter \"" + key + "\" (see `sphc models`)");
  }
  return Status::Ok();
}

}  // namespace sphc
