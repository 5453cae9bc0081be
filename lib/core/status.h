// Status and Result: how the library reports errors in data or options.
// The library never prints and never exits; only cli/ turns a Status into an exit code.
// Messages name the file (when there is one) and the violated constraint.
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace sphc {

enum class ErrorCode {
  kOk = 0,
  kInvalidArgument,  // an option, a spec string or a budget is wrong
  kIo,               // a file cannot be read or written
  kBadImage,         // an image exists but cannot be used (layout, size, values)
  kCorruptBlob,      // a blob fails validation
  kUnsupported,      // valid request this build or model cannot serve (e.g. domain)
  kNumerical,        // a fit failed numerically
};

class [[nodiscard]] Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Error(ErrorCode code, std::string message) { return Status(code, std::move(message)); }
  static Status Invalid(std::string message) { return Error(ErrorCode::kInvalidArgument, std::move(message)); }
  static Status Io(std::string message) { return Error(ErrorCode::kIo, std::move(message)); }
  static Status BadImage(std::string message) { return Error(ErrorCode::kBadImage, std::move(message)); }
  static Status Corrupt(std::string message) { return Error(ErrorCode::kCorruptBlob, std::move(message)); }
  static Status Unsupported(std::string message) { return Error(ErrorCode::kUnsupported, std::move(message)); }
  static Status Numerical(std::string message) { return Error(ErrorCode::kNumerical, std::move(message)); }

  bool ok() const { return code_ == ErrorCode::kOk; }
  explicit operator bool() const { return ok(); }
  ErrorCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // Prefixes context, e.g. the file name: "sky.exr: faces differ in size".
  Status WithContext(const std::string& context) const {
    if (ok()) return *this;
    return Status(code_, context + ": " + message_);
  }

 private:
  Status(ErrorCode code, std::string message) : code_(code), message_(std::move(message)) {}
  ErrorCode code_ = ErrorCode::kOk;
  std::string message_;
};

// A value or the Status explaining why there is none.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit on purpose
  Result(Status status) : status_(std::move(status)) {}  // NOLINT
  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

#define SPHC_RETURN_IF_ERROR(expr)        \
  do {                                    \
    ::sphc::Status sphc_status_ = (expr); \
    if (!sphc_status_.ok()) return sphc_status_; \
  } while (0)

}  // namespace sphc
