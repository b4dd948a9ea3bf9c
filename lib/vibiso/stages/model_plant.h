// The controller's plant model from a model file (files/model_file.h): the impulse response
// (FIR) the LMS filters its reference through and the adjoint law runs backwards, and the
// frequency response at the controlled frequencies the frequency-domain clear box learns with.
//
// `which` names the model (PlantModelChoice); auto takes the first present in `preference`
// order. InputError naming the file when the requested one is absent.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/dsp/fir.h"
#include "vibiso/files/model_file.h"

namespace vibiso {

// Which of a model file's plant models the controller's plant comes from (--plant).
enum class PlantModelChoice {
  kAuto,      // "auto": the first the file holds, in the caller's order of preference
  kOkid,      // "okid": the state space of OKID
  kClearBox,  // "clearbox": the disturbance-free ARX of eq. (15)
  kFir,       // "fir": the FRF-derived FIR
  // "fd": the frequency-domain estimate at the controlled frequencies (/frequency_points,
  // ident/frequency_points.h): a response at those frequencies only, so fdcb alone can use it
  // (no FIR, not in any auto preference).
  kFd,
};
std::string ToString(PlantModelChoice which);
// UsageError "<what>: expected auto, okid, clearbox, fir or fd, got '<name>'" for an unknown name.
PlantModelChoice PlantModelChoiceFromString(const std::string& name, const std::string& what);

// J = taps. UsageError for kFd (a response at a few frequencies has no impulse response).
// A FIR from the model file is truncated or zero-padded to J taps. *source says which
// model it came from, for people.
FirModel PlantFirFromModel(const ModelFile& model, PlantModelChoice which, int taps,
                           const std::vector<PlantModelChoice>& preference, std::string* source);

// PlantFirFromModel by preference okid, clearbox, fir, dt set from the model's fs when unknown,
// with a deliberate model error for robustness studies (control/plant_fir.h PerturbFir: taps
// times scale, delayed `delay` samples), noted in *notes when there is one.
//
// A plant whose impulse response rings on past the J taps is noted too (one line), found on
// the model's response continued to max(16 J, 8192) taps (control/plant_fir.h):
//  - at the controlled `frequencies_hz` (the adjoint's, the model's tones for melms), when the
//    J-tap response is more than kFirResponseNoteFraction off the model's at one of them: the
//    worst frequency, the error, and the J' that brings every one within
//    kFirResponseKeepTolerance;
//  - otherwise when more than kFirTruncationNoteFraction of the impulse-response energy (all
//    channel pairs together) lies beyond tap J: the fraction, the worst pair, and the J' that
//    holds kFirTruncationKeepFraction of it.
// J' is advised as `--plant-taps J'`, or, with `period` > 0 (the adjoint law, whose J may not
// exceed its period N), as `--period N' --plant-taps J'` with N' the smallest multiple of
// `period` >= J'. Only checked when some pair's truncation_error exceeds
// kFirTruncationPrecheckFraction (the continuation costs up to 16 x 8192 model steps).
inline constexpr double kFirResponseNoteFraction = 0.10;
inline constexpr double kFirResponseKeepTolerance = 0.02;
inline constexpr double kFirTruncationNoteFraction = 0.05;
inline constexpr double kFirTruncationKeepFraction = 0.99;
inline constexpr double kFirTruncationPrecheckFraction = 0.01;
FirModel PlantFirWithModelError(const ModelFile& model, PlantModelChoice which, int taps,
                                double scale, int delay, std::string* source,
                                std::vector<std::string>* notes,
                                const std::vector<double>& frequencies_hz = {}, int period = 0);

// G(e^{i 2 pi f / fs}) (q x m) at each frequency, from the model `which` selects. kFd: the stored
// estimate at each frequency (FrequencyPointIndex), InputError naming the file and the stored
// frequencies for one it does not hold.
std::vector<Eigen::MatrixXcd> PlantResponseFromModel(
    const ModelFile& model, PlantModelChoice which, const std::vector<double>& frequencies_hz,
    const std::vector<PlantModelChoice>& preference, std::string* source);

// The index of the stored frequency nearest f in the model file's /frequency_points, within
// kFrequencyPointMatchFraction of the estimate's bin spacing fs / L (or 1e-9 relative): the
// estimate averages G over its window's main lobe, +-2 fs / L, so a shift of 5 % of fs / L (the
// 120 Hz given for a tone fitted at 119.998 Hz) is well inside what it already smooths over.
// -1 when the file has none or no stored frequency that close.
inline constexpr double kFrequencyPointMatchFraction = 0.05;
int FrequencyPointIndex(const ModelFile& model, double frequency_hz);

}  // namespace vibiso
