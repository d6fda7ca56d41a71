// A double as text for error messages: every digit needed to read it back (17 significant).
#pragma once

#include <sstream>
#include <string>

namespace scole {

inline std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace scole
