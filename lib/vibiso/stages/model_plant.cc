#include "vibiso/stages/model_plant.h"

#include <fmt/format.h>

#include <algorithm>

#include "vibiso/control/plant_fir.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/ident/arx.h"
#include "vibiso/plant/frequency_response.h"

namespace vibiso {
namespace {

constexpr const char* kChoiceNames[] = {"auto", "okid", "clearbox", "fir", "fd"};
constexpr int kChoiceCount = 5;

bool Has(const ModelFile& mf, PlantModelChoice which) {
  switch (which) {
    case PlantModelChoice::kOkid:
      return mf.state_space.has_value();
    case PlantModelChoice::kClearBox:
      return mf.disturbance_free.has_value();
    case PlantModelChoice::kFir:
      return mf.fir.has_value();
    case PlantModelChoice::kFd:
      return mf.frequency_points.has_value();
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
      if (which == PlantModelChoice::kFd) {
        throw InputError(mf.path +
                         ": --plant fd: the model file has no frequency_points group "
                         "(identify --frequencies F1,... on a log with excitation)");
      }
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
  throw UsageError(what + ": expected auto, okid, clearbox, fir or fd, got '" + name + "'");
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
  if (which == PlantModelChoice::kFd) {
    throw UsageError(
        "--plant fd: the frequency-domain estimate holds G at the controlled "
        "frequencies only, no impulse response; use it with --method fdcb, or "
        "--plant okid, clearbox or fir");
  }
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

namespace {

// "32 ms" below a second, "4 s" from there (a measured record may be sampled at 1 Hz).
std::string Duration(double seconds) {
  return seconds < 1.0 ? ShortNumber(1e3 * seconds, 3) + " ms" : ShortNumber(seconds, 3) + " s";
}

// The one-line note of PlantFirWithModelError when J taps cut the plant's response short.
void NoteTruncation(const ModelFile& mf, PlantModelChoice which, int taps, int period,
                    const std::vector<double>& frequencies_hz,
                    const std::vector<PlantModelChoice>& preference,
                    std::vector<std::string>* notes) {
  // A model's own FIR (method frf) holds only its taps: nothing to continue.
  if (Resolve(mf, which, preference) == PlantModelChoice::kFir) return;
  // Long enough to find J' for a plant that rings for seconds at a few kHz; the tail beyond it
  // comes from the long FIR's own estimate (16 times further).
  constexpr int kMinLongTaps = 8192;
  const int long_taps = std::max(16 * taps, kMinLongTaps);
  std::string unused;
  const FirModel long_fir = PlantFirFromModel(mf, which, long_taps, preference, &unused);
  const FirEnergyCover energy = CoverOfFirstTaps(long_fir, taps, kFirTruncationKeepFraction);
  const FirResponseCover response =
      ResponseCoverOfFirstTaps(long_fir, taps, frequencies_hz, kFirResponseKeepTolerance);
  const bool by_response = response.worst_error > kFirResponseNoteFraction;
  if (!by_response && energy.lost_fraction <= kFirTruncationNoteFraction) return;

  const int needed = by_response ? response.taps_within : energy.taps_holding;
  const std::string target =
      by_response ? ShortNumber(100 * kFirResponseKeepTolerance, 3) +
                        " % of the model's response at every controlled frequency"
                  : ShortNumber(100 * kFirTruncationKeepFraction, 3) + " % of the energy";
  const std::string verb = by_response ? "comes within " : "holds ";
  std::string advice;
  if (needed == 0) {
    advice = "even a " + std::to_string(long_fir.length() / 2) + "-tap FIR falls short of " +
             target + " (a mode on or near the unit circle)";
  } else if (period > 0 && needed > period) {
    const int n = (needed + period - 1) / period * period;
    advice = "with --period " + std::to_string(n) + " --plant-taps " + std::to_string(needed) +
             " it " + verb + target;
  } else {
    advice = "with --plant-taps " + std::to_string(needed) + " it " + verb + target;
  }
  const std::string what = std::to_string(taps) + " taps (" + Duration(taps / mf.fs) + ")";
  const std::string lost = fmt::format("{:.0f}", 100 * energy.lost_fraction) +
                           " % of the plant model's impulse-response energy";
  if (by_response) {
    notes->push_back("plant FIR cut short: at " + ShortNumber(response.worst_frequency_hz) +
                     " Hz its " + what + " give a response " +
                     fmt::format("{:.0f}", 100 * response.worst_error) +
                     " % off the plant model's (they leave out " + lost + "); " + advice);
    return;
  }
  auto name = [](const std::vector<std::string>& names, Eigen::Index i) {
    return i < static_cast<Eigen::Index>(names.size()) ? names[static_cast<size_t>(i)]
                                                       : std::to_string(i + 1);
  };
  notes->push_back("plant FIR cut short: its " + what + " leave out " + lost + " (pair " +
                   name(mf.output_names, energy.worst_output) + "<-" +
                   name(mf.input_names, energy.worst_input) + ": " +
                   fmt::format("{:.0f}", 100 * energy.worst_pair_lost) +
                   " %), which understates its gain near lightly damped modes; " + advice);
}

}  // namespace

FirModel PlantFirWithModelError(const ModelFile& mf, PlantModelChoice which, int taps, double scale,
                                int delay, std::string* source, std::vector<std::string>* notes,
                                const std::vector<double>& frequencies_hz, int period) {
  const std::vector<PlantModelChoice> preference = {
      PlantModelChoice::kOkid, PlantModelChoice::kClearBox, PlantModelChoice::kFir};
  FirModel fir = PlantFirFromModel(mf, which, taps, preference, source);
  if (fir.dt <= 0) fir.dt = 1.0 / mf.fs;
  if (fir.truncation_error.size() > 0 &&
      fir.truncation_error.maxCoeff() > kFirTruncationPrecheckFraction) {
    NoteTruncation(mf, which, taps, period, frequencies_hz, preference, notes);
  }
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
  if (model == PlantModelChoice::kFd) {
    const FrequencyPointEstimate& e = *mf.frequency_points;
    for (double f : frequencies_hz) {
      const int i = FrequencyPointIndex(mf, f);
      if (i < 0) {
        std::string held;
        for (double h : e.frequency_hz) held += (held.empty() ? "" : ", ") + ShortNumber(h);
        throw InputError(mf.path + ": --plant fd: frequency_points holds " + held + " Hz, not " +
                         ShortNumber(f) +
                         " Hz (identify --frequencies with every controlled frequency)");
      }
      out.push_back(e.response[static_cast<size_t>(i)]);
    }
    *source = "frequency-domain estimate (" + std::to_string(e.blocks) + " blocks of " +
              std::to_string(e.block_length) + " samples)";
    return out;
  }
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

int FrequencyPointIndex(const ModelFile& mf, double frequency_hz) {
  if (!mf.frequency_points) return -1;
  const FrequencyPointEstimate& e = *mf.frequency_points;
  const double tol = std::max(1e-9 * std::abs(frequency_hz),
                              e.block_length > 0 ? kFrequencyPointMatchFraction * mf.fs /
                                                       static_cast<double>(e.block_length)
                                                 : 0.0);
  int best = -1;
  for (size_t i = 0; i < e.frequency_hz.size(); ++i) {
    const double d = std::abs(e.frequency_hz[i] - frequency_hz);
    if (d <= tol &&
        (best < 0 || d < std::abs(e.frequency_hz[static_cast<size_t>(best)] - frequency_hz))) {
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace vibiso
