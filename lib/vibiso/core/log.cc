#include "vibiso/core/log.h"

#include <cmath>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

void CheckAligned(const Signals& s, const Signals& ref, const std::string& name) {
  if (s.samples() != ref.samples()) {
    throw InputError(name + ": has " + std::to_string(s.samples()) + " samples, expected " +
                     std::to_string(ref.samples()) + " like /y");
  }
  if (s.fs != ref.fs) {
    throw InputError(name + ": sample rate " + std::to_string(s.fs) + " Hz differs from /y's " +
                     std::to_string(ref.fs) + " Hz");
  }
}

}  // namespace

void Log::Validate(const std::string& what) const {
  y.Validate(what + ":/y");
  if (y.channels() < 1) throw InputError(what + ":/y: a log needs at least one sensor channel");
  if (y.samples() < 1) throw InputError(what + ":/y: a log needs at least one sample");
  // u may have zero channels (output-only record) but then still carries fs and length.
  u.Validate(what + ":/u");
  CheckAligned(u, y, what + ":/u");
  if (x) {
    x->Validate(what + ":/x");
    CheckAligned(*x, y, what + ":/x");
  }
  if (truth) {
    truth->disturbance.Validate(what + ":/truth/disturbance");
    CheckAligned(truth->disturbance, y, what + ":/truth/disturbance");
    if (truth->disturbance.channels() != y.channels()) {
      throw InputError(what + ":/truth/disturbance: expected " + std::to_string(y.channels()) +
                       " channels like /y");
    }
    if (!truth->sensor_noise.empty()) {
      truth->sensor_noise.Validate(what + ":/truth/sensor_noise");
      CheckAligned(truth->sensor_noise, y, what + ":/truth/sensor_noise");
    }
    if (truth->plant) {
      truth->plant->Validate(what + ":/truth/plant");
      if (truth->plant->inputs() != u.channels() || truth->plant->outputs() != y.channels()) {
        throw InputError(what + ":/truth/plant: expected " + std::to_string(u.channels()) +
                         " inputs and " + std::to_string(y.channels()) + " outputs like /u, /y");
      }
      if (std::abs(truth->plant->dt * y.fs - 1.0) > 1e-9) {
        throw InputError(what + ":/truth/plant: dt must be 1/fs");
      }
    }
  }
}

}  // namespace vibiso
