// Diagnostics: the one error type of graspflow.
//
// A Status is what a stage returns from open, process and close: ok, or an error with a
// message. Errors are values, not exceptions thrown across threads; the engine converts an
// exception that escapes a stage into a Status as well, so nothing leaves a worker unreported.
//
// A Diagnostic is a load-time error with the place in the graph file (or on the command line)
// that caused it, printed as `FILE:LINE:COL: error: MESSAGE` like a compiler's.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace graspflow {

class Status {
 public:
  static Status ok() { return Status(); }
  static Status error(std::string message) { return Status(std::move(message)); }

  bool is_ok() const { return !failed_; }
  const std::string& message() const { return message_; }

 private:
  Status() = default;
  explicit Status(std::string message) : failed_(true), message_(std::move(message)) {}
  bool failed_ = false;
  std::string message_;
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
