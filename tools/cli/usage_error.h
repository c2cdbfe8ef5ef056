#pragma once
#include <stdexcept>

namespace adam::cli {

// Bad command line: the CLI prints the message and where the command's usage is, and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace adam::cli
