#include "vibiso/core/state_space.h"

#include <cmath>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"

namespace vibiso {
bool StateSpace::IsValid(const std::string& what, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = what + ": " + m;
    return false;
  };
  const Eigen::Index n = A.rows();
  if (A.cols() != n) return fail("A must be square, got " + CompactShapeText(A));
  if (B.rows() != n)
    return fail("B must have " + std::to_string(n) + " rows, got " + CompactShapeText(B));
  if (C.cols() != n)
    return fail("C must have " + std::to_string(n) + " columns, got " + CompactShapeText(C));
  if (D.rows() != C.rows() || D.cols() != B.cols()) {
    return fail("D must be " + std::to_string(C.rows()) + "x" + std::to_string(B.cols()) +
                ", got " + CompactShapeText(D));
  }
  if (!(dt >= 0.0) || !std::isfinite(dt)) return fail("dt must be >= 0 s and finite");
  if (!A.allFinite() || !B.allFinite() || !C.allFinite() || !D.allFinite()) {
    return fail("a matrix entry is not finite");
  }
  auto check_len = [&](const std::vector<std::string>& v, Eigen::Index len, const char* label) {
    return v.empty() || v.size() == static_cast<size_t>(len)
               ? std::string()
               : std::string(label) + " must have " + std::to_string(len) + " entries";
  };
  for (const std::string& m : {check_len(input_names, B.cols(), "input_names"),
                               check_len(input_units, B.cols(), "input_units"),
                               check_len(output_names, C.rows(), "output_names"),
                               check_len(output_units, C.rows(), "output_units"),
                               check_len(state_names, n, "state_names")}) {
    if (!m.empty()) return fail(m);
  }
  return true;
}

void StateSpace::Validate(const std::string& what) const {
  std::string why;
  if (!IsValid(what, &why)) throw InputError(why);
}

}  // namespace vibiso
