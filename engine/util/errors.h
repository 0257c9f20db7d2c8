// Error types shared by every layer. The command line maps them to exit statuses:
// InputError -> 2 (bad usage or bad input, one line naming the file/key/line), anything else -> 1.
#pragma once
#include <stdexcept>
#include <string>

namespace spreadlab {

// Bad input from the user: a scene key, a CSV line, an option. The message must name where
// (file, key or line) and what is wrong, in one line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& msg) : std::runtime_error(msg) {}
};

// The simulation became invalid (NaN, runaway speed): names the step and clump and a hint.
class BlowUpError : public std::runtime_error {
 public:
  explicit BlowUpError(const std::string& msg) : std::runtime_error(msg) {}
};

}  // namespace spreadlab
