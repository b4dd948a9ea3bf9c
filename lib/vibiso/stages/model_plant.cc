#include "vibiso/stages/model_plant.h"

#include <algorithm>

#include "vibiso/control/plant_fir.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/ident/arx.h"
#include "vibiso/plant/frequency_response.h"

namespace vibiso {
namespace {

bool Has(const ModelFile& mf, const std::string& which) {
  if (which == "okid") return mf.state_space.has_value();
  if (which == "clearbox") return mf.disturbance_free.has_value();
  if (which == "fir") return mf.fir.has_value();
  return false;
}

// The model `which` names, resolved against the file: auto takes the first of `preference`
// the file holds.
std::string Resolve(const ModelFile& mf, const std::string& which,
                    const std::vector<std::string>& preference) {
  if (which == "okid" || which == "clearbox" || which == "fir") {
    if (!Has(mf, which)) {
      throw InputError(mf.path + ": --plant " + which + ": the model file has no " + which +
                       " group");
    }
    return which;
  }
  if (which != "auto") {
    throw UsageError("--plant: expected auto, okid, clearbox or fir, got '" + which + "'");
  }
  for (const auto& p : preference) {
    if (Has(mf, p)) return p;
  }
  throw InputError(mf.path + ": the model file holds no plant model (okid, clearbox or fir)");
}

}  // namespace

FirModel PlantFirFromModel(const ModelFile& mf, const std::string& which, int taps,
                           const std::vector<std::string>& preference, std::string* source) {
  const std::string model = Resolve(mf, which, preference);
  if (model == "okid") {
    *source = "OKID state space (" + std::to_string(mf.state_space->states()) + " states)";
    return FirFromStateSpace(*mf.state_space, taps);
  }
  if (model == "clearbox") {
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

FirModel PlantFirWithModelError(const ModelFile& mf, const std::string& which, int taps,
                                double scale, int delay, std::string* source,
                                std::vector<std::string>* notes) {
  FirModel fir = PlantFirFromModel(mf, which, taps, {"okid", "clearbox", "fir"}, source);
  if (fir.dt <= 0) fir.dt = 1.0 / mf.fs;
  if (scale != 1.0 || delay != 0) {
    PerturbFir(&fir, scale, delay);
    notes->push_back("deliberate model error: plant FIR times " + ShortNumber(scale) +
                     ", delayed " + std::to_string(delay) + " samples");
  }
  return fir;
}

std::vector<Eigen::MatrixXcd> PlantResponseFromModel(const ModelFile& mf, const std::string& which,
                                                     const std::vector<double>& frequencies_hz,
                                                     const std::vector<std::string>& preference,
                                                     std::string* source) {
  const std::string model = Resolve(mf, which, preference);
  std::vector<Eigen::MatrixXcd> out;
  for (double f : frequencies_hz) {
    if (model == "okid") {
      out.push_back(FrequencyResponse(*mf.state_space, f));
    } else if (model == "clearbox") {
      ArxModel arx = *mf.disturbance_free;
      if (arx.dt <= 0) arx.dt = 1.0 / mf.fs;
      out.push_back(ArxFrequencyResponse(arx, f));
    } else {
      out.push_back(FirFrequencyResponse(*mf.fir, f));
    }
  }
  if (model == "okid") {
    *source = "OKID state space (" + std::to_string(mf.state_space->states()) + " states)";
  } else if (model == "clearbox") {
    *source = "disturbance-free ARX (order " + std::to_string(mf.disturbance_free->order()) + ")";
  } else {
    *source = "FRF FIR (" + std::to_string(mf.fir->length()) + " taps)";
  }
  return out;
}

}  // namespace vibiso
