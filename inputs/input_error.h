#pragma once
#include <stdexcept>
#include <string>

namespace adam {

// A bad input file. The message always starts with "file:line:col: " (or "file: " when no
// position applies) and names the key, what was expected and what was found.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace adam
