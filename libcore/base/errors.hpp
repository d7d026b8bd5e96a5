// The base room (below io and cli): the two error kinds every tool reports (style.md: exit 1 data/runtime error, 2 usage error).
// Thrown anywhere below a tool's main; the runner prints "tool: file: reason" and exits.
#pragma once
#include <stdexcept>
#include <string>

namespace gran {

// Bad or unreadable input, failed computation, failed write: exit code 1.
struct DataError : std::runtime_error {
  DataError(const std::string& file, const std::string& reason)
      : std::runtime_error(file.empty() ? reason : file + ": " + reason) {}
  explicit DataError(const std::string& reason) : std::runtime_error(reason) {}
};

// Bad command line (contradictory or out-of-range options): exit code 2.
struct UsageError : std::runtime_error {
  explicit UsageError(const std::string& msg) : std::runtime_error(msg) {}
};

}  // namespace gran
