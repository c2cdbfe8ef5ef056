#pragma once
// Error channels of adam (docs/ARCHITECTURE.md, "Errors"):
//  - NumericalError: a computation that cannot produce a trustworthy answer (singular mass
//    matrix, unstable fit, CVODE failure). The message names the quantity and the value.
//  - std::invalid_argument: API misuse (wrong sizes, names); the message names the object and
//    the sizes. A deck that passed the reader should never trigger one.
//  - adam::InputError (inputs/input_error.h): a bad file; the message starts with file:line:col.
#include <sstream>
#include <stdexcept>
#include <string>

namespace adam {

class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A value as operator<< prints it, for messages.
template <typename T>
std::string ToText(const T& value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// API misuse: throws std::invalid_argument(what) unless ok.
inline void RequireArgument(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace adam
