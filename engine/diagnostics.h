// Diagnostics: the one error type of graspflow.
//
// A Status is what anything that can fail returns: ok, or an error with a message that says
// why (a stage's open, process and close; loading a key file; opening an LCM connection). A
// Result<T> is a T or the Status that says why there is none. Errors are values, not
// exceptions thrown across threads and not `std::string& error` out-parameters; the engine
// converts an exception that escapes a stage into a Status as well, so nothing leaves a
// worker unreported. Both are [[nodiscard]]: a failure cannot be dropped by accident.
//
//   Result<CommandKey> key = CommandKey::load(path);
//   if (!key) return key.status();         // or key.status().message() to print
//   key->sign(command);
//
// A Diagnostic is a load-time error with the place in the graph file (or on the command line)
// that caused it, printed as `FILE:LINE:COL: error: MESSAGE` like a compiler's.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace graspflow {

class [[nodiscard]] Status {
 public:
  static Status ok() { return Status(); }
  static Status error(std::string message) { return Status({}, std::move(message)); }
  /// An error with a short machine-readable reason beside the message (a driver's rejection
  /// `stale`, a grasp's `workspace`), for counters and messages on the bus.
  static Status refused(std::string reason, std::string message) {
    return Status(std::move(reason), std::move(message));
  }

  bool is_ok() const { return !failed_; }
  const std::string& message() const { return message_; }
  /// The reason given to refused(); empty for ok and for error().
  const std::string& reason() const { return reason_; }

 private:
  Status() = default;
  Status(std::string reason, std::string message)
      : failed_(true), reason_(std::move(reason)), message_(std::move(message)) {}
  bool failed_ = false;
  std::string reason_;
  std::string message_;
};

/// A value, or the error that says why there is none.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)), status_(Status::ok()) {}  // NOLINT: implicit by design
  /// An error; an ok Status here is a bug in the caller.
  Result(Status error) : status_(std::move(error)) {  // NOLINT: implicit by design
    if (status_.is_ok()) throw std::logic_error("Result made from an ok Status without a value");
  }

  bool is_ok() const { return value_.has_value(); }
  explicit operator bool() const { return is_ok(); }
  const Status& status() const { return status_; }
  /// The error's message; empty when there is a value.
  const std::string& message() const { return status_.message(); }

  T& value() { return checked(); }
  const T& value() const { return const_cast<Result*>(this)->checked(); }
  T& operator*() { return checked(); }
  const T& operator*() const { return value(); }
  T* operator->() { return &checked(); }
  const T* operator->() const { return &value(); }

 private:
  T& checked() {
    if (!value_) throw std::logic_error("Result read without a value: " + status_.message());
    return *value_;
  }
  std::optional<T> value_;
  Status status_;
};

/// Where something was written: a graph file's line and column (1-based), or a command-line
/// argument (file "command line", line 0).
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;

  std::string str() const;
};

struct Diagnostic {
  SourceLocation where;
  std::string message;

  std::string str() const { return where.str() + ": error: " + message; }
};

/// Collects every error found, so that `graspflow check` can report all of them at once.
class Diagnostics {
 public:
  void error(SourceLocation where, std::string message) {
    list_.push_back({std::move(where), std::move(message)});
  }
  bool empty() const { return list_.empty(); }
  size_t size() const { return list_.size(); }
  const std::vector<Diagnostic>& list() const { return list_; }
  std::string str() const;

 private:
  std::vector<Diagnostic> list_;
};

}  // namespace graspflow
