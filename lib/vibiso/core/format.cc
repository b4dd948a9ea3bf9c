#include "vibiso/core/format.h"

#include <iomanip>
#include <sstream>

namespace vibiso {

std::string ShortNumber(double v, int significant) {
  std::ostringstream s;
  s << std::setprecision(significant) << v;
  return s.str();
}

}  // namespace vibiso
