// vibiso::Error: the one exception type for bad input, broken contracts and numerical failure.
//
// Every message names the file, dataset, column or option at fault and what was expected, in one
// line, so `main` can print it as is. The kind selects the documented exit code (docs/cli.md).
#pragma once

#include <stdexcept>
#include <string>

namespace vibiso {

enum class ErrorKind {
  kUsage = 2,      // a command-line option or study-file key is missing, unknown or out of range
  kInput = 3,      // an input file is missing, unreadable, malformed or fails validation
  kNumerical = 4,  // a computation failed (singular matrix, no convergence, unstable model)
  kOutput = 5,     // an output could not be written (permissions, disk full, target is an input)
};

// Exit code for a kind; 1 is reserved for internal errors (a bug), 0 for success.
int ExitCode(ErrorKind kind);
const char* ToString(ErrorKind kind);

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

// Shorthands used throughout: throw UsageError("--duration: expected a positive number of seconds").
inline Error UsageError(const std::string& m) { return Error(ErrorKind::kUsage, m); }
inline Error InputError(const std::string& m) { return Error(ErrorKind::kInput, m); }
inline Error NumericalError(const std::string& m) { return Error(ErrorKind::kNumerical, m); }
inline Error OutputError(const std::string& m) { return Error(ErrorKind::kOutput, m); }

}  // namespace vibiso
