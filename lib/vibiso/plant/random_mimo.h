// random-mimo: a random stable continuous-time MIMO plant for tests, benchmarks and demos.
//
// Built in modal form and hidden behind a random real similarity T:
//   mode i (states 2i, 2i+1):  A_i = [[0, w_i], [-w_i, -2 zeta_i w_i]],   B_i = w_i [0; b_i^T]
// so each mode's DC gain is c_i1 b_i (order one) and its resonant peak about 1 / (2 zeta_i).
// An odd state count adds one real pole at -w_0 with B = w_0 b_0. Then
//   A = T Am T^-1,  B = T Bm,  C = Cm T^-1,  T = Q diag(s) with Q random orthogonal, s in [0.5, 2]
// (cond(T) <= 4, so the realisation is well scaled). Entries of b, Cm and Bw are N(0, 1) (Cm and
// the disturbance gains divided by sqrt(#modes)); D = 0 unless `feedthrough` > 0, then
// D = feedthrough * N(0, 1). Natural frequencies are log-uniform in [f_min, f_max] Hz, damping
// ratios uniform in [zeta_min, zeta_max]. Deterministic for a seed (std::mt19937_64).
// Inputs, outputs and disturbance sources are generic volts.
#pragma once

#include <cstdint>

#include "vibiso/plant/plant_model.h"

namespace vibiso {

struct RandomMimoParams {
  int states = 8;          // n in [1, 200]
  int inputs = 2;          // m in [1, 50]
  int outputs = 2;         // q in [1, 50]
  int disturbances = 1;    // d in [1, 50], sources entering through Bw (Dw = 0)
  std::uint64_t seed = 1;  // std::mt19937_64 seed, [0, 2^53]
  double f_min = 10.0;     // Hz, lowest natural frequency, > 0
  double f_max = 200.0;    // Hz, highest natural frequency, >= f_min
  double zeta_min = 0.01;  // damping ratio range, (0, 1]
  double zeta_max = 0.1;
  double feedthrough = 0.0;  // scale of the random D, >= 0 (0: strictly proper)
  double fs = 1000.0;        // Hz, default sample rate reported as default_fs, > 0
};

// Throws UsageError naming the parameter for a value out of range (or f_max < f_min,
// zeta_max < zeta_min).
PlantModel MakeRandomMimo(const RandomMimoParams& params = {});

// Defaults with overrides applied by name (the field names above); UsageError for an unknown
// name (listing the valid ones) or a non-integer count.
RandomMimoParams RandomMimoParamsWithOverrides(const ParamMap& overrides);

}  // namespace vibiso
