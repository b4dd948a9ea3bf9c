#include "vibiso/core/error.h"

namespace vibiso {

int ExitCode(ErrorKind kind) { return static_cast<int>(kind); }

const char* ToString(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kUsage:
      return "usage";
    case ErrorKind::kInput:
      return "input";
    case ErrorKind::kNumerical:
      return "numerical";
    case ErrorKind::kOutput:
      return "output";
  }
  return "unknown";
}

}  // namespace vibiso
