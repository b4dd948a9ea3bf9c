#include "vibiso/core/signals.h"

#include <cmath>
#include <set>

#include "vibiso/core/error.h"

namespace vibiso {

bool Signals::IsValid(const std::string& what, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = what + ": " + m;
    return false;
  };
  if (!(fs > 0.0) || !std::isfinite(fs)) {
    return fail("sample rate must be a positive finite number of Hz, got " + std::to_string(fs));
  }
  if (names.size() != static_cast<size_t>(data.cols())) {
    return fail("expected " + std::to_string(data.cols()) + " channel names, got " +
                std::to_string(names.size()));
  }
  if (units.size() != static_cast<size_t>(data.cols())) {
    return fail("expected " + std::to_string(data.cols()) + " channel units, got " +
                std::to_string(units.size()));
  }
  std::set<std::string> seen;
  for (const auto& n : names) {
    if (n.empty()) return fail("a channel name is empty");
    if (!seen.insert(n).second) return fail("duplicate channel name '" + n + "'");
  }
  for (Eigen::Index c = 0; c < data.cols(); ++c) {
    for (Eigen::Index k = 0; k < data.rows(); ++k) {
      if (!std::isfinite(data(k, c))) {
        return fail("channel '" + names[c] + "' has a non-finite value at sample " +
                    std::to_string(k));
      }
    }
  }
  return true;
}

void Signals::Validate(const std::string& what) const {
  std::string why;
  if (!IsValid(what, &why)) throw InputError(why);
}

Eigen::VectorXd Signals::Rms() const {
  if (data.rows() == 0) return Eigen::VectorXd::Zero(data.cols());
  return (data.colwise().squaredNorm() / static_cast<double>(data.rows())).cwiseSqrt().transpose();
}

std::vector<std::string> NumberedNames(const std::string& prefix, int count) {
  std::vector<std::string> out;
  out.reserve(count);
  for (int i = 1; i <= count; ++i) out.push_back(prefix + std::to_string(i));
  return out;
}

}  // namespace vibiso
