#include "vibiso/stages/model_plant.h"

#include <algorithm>

#include "vibiso/control/plant_fir.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/ident/arx.h"
#include "vibiso/plant/frequency_response.h"

namespace vibiso {
namespace {

constexpr const char* kChoiceNames[] = {"auto", "okid", "clearbox", "fir"};
constexpr int kChoiceCount = 4;

bool Has(const ModelFile& mf, PlantModelChoice which) {
  switch (which) {
    case PlantModelChoice::kOkid:
      return mf.state_space.has_value();
    case PlantModelChoice::kClearBox:
      return mf.disturbance_free.has_value();
    case PlantModelChoice::kFir:
      return mf.fir.has_value();
    case PlantModelChoice::kAuto:
      break;
  }
  return false;
}

// The model `which` names, resolved against the file: auto takes the first of `preference`
// the file holds.
PlantModelChoice Resolve(const ModelFile& mf, PlantModelChoice which,
                         const std::vector<PlantModelChoice>& preference) {
  if (which != PlantModelChoice::kAuto) {
    if (!Has(mf, which)) {
      throw InputError(mf.path + ": --plant " + ToString(which) + ": the model file has no " +
                       ToString(which) + " group");
    }
    return which;
  }
  for (PlantModelChoice p : preference) {
    if (Has(mf, p)) return p;
  }
  throw InputError(mf.path + ": the model file holds no plant model (okid, clearbox or fir)");
}

}  // namespace

std::string ToString(PlantModelChoice which) { return kChoiceNames[static_cast<int>(which)]; }

PlantModelChoice PlantModelChoiceFromString(const std::string& name, const std::string& what) {
  for (int i = 0; i < kChoiceCount; ++i) {
    if (name == kChoiceNames[i]) return static_cast<PlantModelChoice>(i);
  }
  throw UsageError(what + ": expected auto, okid, clearbox or fir, got '" + name + "'");
}

namespace {
// "OKID state space (n states)", or "n4sid ..." for a subspace model (same members, model_file.h).
std::string StateSpaceSource(const ModelFile& mf) {
  return std::string(mf.method == "n4sid" ? "n4sid" : "OKID") + " state space (" +
         std::to_string(mf.state_space->states()) + " states)";
}
}  // namespace

FirModel PlantFirFromModel(const ModelFile& mf, PlantModelChoice which, int taps,
                           const std::vector<PlantModelChoice>& preference, std::string* source) {
  const PlantModelChoice model = Resolve(mf, which, preference);
  if (model == PlantModelChoice::kOkid) {
    *source = StateSpaceSource(mf);
    return FirFromStateSpace(*mf.state_space, taps);
  }
  if (model == PlantModelChoice::kClearBox) {
    *source = "disturbance-free ARX (order " + std::to_string(mf.disturbance_free->order()) + ")";
    FirModel fir = FirFromArx(*mf.disturbance_free, taps);
    if (fir.dt <= 0) fir.dt = 1.0 / mf.fs;
    return fir;
  }
  FirModel fir = *mf.fir;
  *source = "FRF FIR (" + std::to_string(fir.length()) + " taps)";
  if (fir.length() > taps) {
    fir.taps.resize(static_cast<size_t>(taps));
  } else {
    while (fir.length() < taps) {
      fir.taps.push_back(Eigen::MatrixXd::Zero(fir.taps[0].rows(), fir.taps[0].cols()));
    }
  }
  return fir;
}

FirModel PlantFirWithModelError(const ModelFile& mf, PlantModelChoice which, int taps, double scale,
                                int delay, std::string* source, std::vector<std::string>* notes) {
  FirModel fir = PlantFirFromModel(
      mf, which, taps,
      {PlantModelChoice::kOkid, PlantModelChoice::kClearBox, PlantModelChoice::kFir}, source);
  if (fir.dt <= 0) fir.dt = 1.0 / mf.fs;
  if (scale != 1.0 || delay != 0) {
    PerturbFir(&fir, scale, delay);
    notes->push_back("deliberate model error: plant FIR times " + ShortNumber(scale) +
                     ", delayed " + std::to_string(delay) + " samples");
  }
  return fir;
}

std::vector<Eigen::MatrixXcd> PlantResponseFromModel(
    const ModelFile& mf, PlantModelChoice which, const std::vector<double>& frequencies_hz,
    const std::vector<PlantModelChoice>& preference, std::string* source) {
  const PlantModelChoice model = Resolve(mf, which, preference);
  std::vector<Eigen::MatrixXcd> out;
  for (double f : frequencies_hz) {
    if (model == PlantModelChoice::kOkid) {
      out.push_back(FrequencyResponse(*mf.state_space, f));
    } else if (model == PlantModelChoice::kClearBox) {
      ArxModel arx = *mf.disturbance_free;
      if (arx.dt <= 0) arx.dt = 1.0 / mf.fs;
      out.push_back(ArxFrequencyResponse(arx, f));
    } else {
      out.push_back(FirFrequencyResponse(*mf.fir, f));
    }
  }
  if (model == PlantModelChoice::kOkid) {
    *source = StateSpaceSource(mf);
  } else if (model == PlantModelChoice::kClearBox) {
    *source = "disturbance-free ARX (order " + std::to_string(mf.disturbance_free->order()) + ")";
  } else {
    *source = "FRF FIR (" + std::to_string(mf.fir->length()) + " taps)";
  }
  return out;
}

}  // namespace vibiso
