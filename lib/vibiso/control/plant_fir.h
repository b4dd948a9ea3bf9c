// The plant FIR model a filtered-x controller filters its reference through (Agrawal & Chen
// 2004, sec. 3.1: "a state space ... model can be obtained offline ... then it can be converted
// to the FIR format"), from a discrete state-space model or an ARX model, and a deliberate model
// error for robustness studies.
//
//   y(k) = sum_{j=0..J-1} G_j u(k - j),   G_j q x m   (dsp/fir.h, FirModel)
//
// State space x(k+1) = A x(k) + B u(k), y(k) = C x(k) + D u(k):
//   G_0 = D,   G_j = C A^{j-1} B   (j >= 1, the Markov parameters).
// ARX, eq. (9), y(k) = sum_{i=1..p} alpha_i y(k-i) + sum_{i=1..p} beta_i u(k-i):
//   H_0 = 0,   H_k = beta_k + sum_{i=1..min(k,p)} alpha_i H_{k-i}   (beta_k = 0 for k > p).
//
// FirModel::truncation_error(a, b) is the fraction of the channel pair's impulse-response energy
// beyond the J kept taps, sum_{n>=J} g_ab(n)^2 / sum_n g_ab(n)^2, estimated by continuing the
// impulse response to at most 16 J samples; the continuation stops early once a whole block of
// J further samples adds less than 1e-15 of each pair's running energy (the response has died
// out). A pair with no response at all has error 0. For a plant with a mode on or outside the
// unit circle the 16 J cap makes the estimate a lower bound.
// Details and test figures: docs/algorithms.md, "Plant FIR for filtered-x LMS".
#pragma once

#include "vibiso/core/state_space.h"
#include "vibiso/dsp/fir.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

// J = taps >= 1 (UsageError otherwise). The model must be discrete (dt > 0; UsageError for a
// continuous one) and valid (StateSpace::Validate, InputError). FirModel::dt = discrete.dt.
// Cost: about 16 J (n^2 m + q n m) multiply-adds at most.
FirModel FirFromStateSpace(const StateSpace& discrete, int taps);

// J = taps >= 1 (UsageError otherwise). InputError for an empty model, an output-only (AR)
// model (m = 0: no input to respond to), blocks of inconsistent shapes or non-finite entries.
// FirModel::dt = model.dt (0 when the ARX sample time is unknown).
FirModel FirFromArx(const ArxModel& model, int taps);

// Deliberate model error: every tap times `scale` (finite; negative flips the sign), then the
// impulse response shifted by delay_samples: > 0 prepends that many zero taps and drops as many
// from the end (the model believes the plant is slower), < 0 drops taps from the start and
// appends zeros (faster). J is unchanged; |delay_samples| < J (UsageError otherwise, as for a
// null model or a model without taps). truncation_error is left as it was: it describes how
// well the J taps hold the plant the model was made from, which the deliberate error does not
// change. PerturbFir(m, 1/s, -d) after PerturbFir(m, s, d) restores m when its last d taps are
// zero.
void PerturbFir(FirModel* model, double scale, int delay_samples);

}  // namespace vibiso
