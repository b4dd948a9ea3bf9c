// sdof and two-mass: the one-dimensional microgravity isolation models of Hampton et al. 1992
// ("MATHEMATICAL MODELS", models 2/3 and the two-mass accelerometer model, eqs. 9-10).
//
// An experiment of mass m is tied to the space-station wall (position d) by umbilicals of
// stiffness k and damping c; a magnetic actuator applies alpha i against it (eq. 2):
//   m x'' + c (x' - d') + k (x - d) + alpha i = 0.
// Everything is SI here; the paper's values (m = 100 lbm, k = 0.3 lbf/ft, c = 0.000622 lbf s/ft)
// are converted with 1 lbm = 0.45359237 kg, 1 lbf = 4.4482216152605 N, 1 ft = 0.3048 m. With
// consistent units they give zeta = c / (2 sqrt(k m)) = 0.032 %, not the 0.1 % the paper prints
// (docs/plants.md explains; override stiffness/damping to choose).
//
// sdof (relative states, acceleration disturbance, as the paper's models 2/3):
//   x1 = x - d (m), x2 = x' - d' (m/s), u = i (A), w = d'' (m/s^2, wall acceleration):
//   x1' = x2,   x2' = (-k x1 - c x2 - alpha u) / m - w          (f = [0, -d''])
//   y1 = x''    = (-k x1 - c x2 - alpha u) / m   experiment absolute acceleration (m/s^2)
//   y2 = x1                                       relative position, experiment - wall (m)
//
// two-mass (experiment m1 = m and an accelerometer proof mass m2 on k2, c2; states as eq. 9b-e):
//   s1 = x1 - d, s2 = x2 - x1, s3 = x1' - d', s4 = x2' - x1'   (m, m, m/s, m/s)
//   m1 x1'' = -k1 s1 - c1 s3 + k2 s2 + c2 s4 - alpha u
//   m2 x2'' = -k2 s2 - c2 s4
//   s3' = x1'' - w,   s4' = x2'' - x1''
//   y1 = -(k2 / m2) s2   calibrated accelerometer reading (m/s^2): equals x1'' well below the
//                        accelerometer resonance sqrt(k2 / m2)
//   y2 = s1              relative position (m)
// with k2 = m2 (2 pi f_a)^2 and c2 = 2 zeta_a sqrt(k2 m2). Both plants are continuous-time.
#pragma once

#include "vibiso/plant/plant_model.h"

namespace vibiso {

// Unit conversions used for the paper's values (exact definitions).
inline constexpr double kPoundMass = 0.45359237;        // kg per lbm
inline constexpr double kPoundForce = 4.4482216152605;  // N per lbf
inline constexpr double kFoot = 0.3048;                 // m per ft

struct HamptonSdofParams {
  double mass = 100 * kPoundMass;                   // kg, > 0 (paper: 100 lbm = 45.36 kg)
  double stiffness = 0.3 * kPoundForce / kFoot;     // N/m, > 0 (paper: 0.3 lbf/ft = 4.378 N/m)
  double damping = 0.000622 * kPoundForce / kFoot;  // N s/m, >= 0 (0.000622 lbf s/ft)
  double alpha = 5 * kPoundForce;                   // N/A, > 0 (5 lbf/A = 22.24 N/A; see docs)
  double fs = 1000.0;                               // Hz, > 0, default sample rate
};

struct HamptonTwoMassParams {
  double mass = 100 * kPoundMass;                   // kg, > 0, experiment m1
  double stiffness = 0.3 * kPoundForce / kFoot;     // N/m, > 0, umbilical k1
  double damping = 0.000622 * kPoundForce / kFoot;  // N s/m, >= 0, umbilical c1
  double alpha = 5 * kPoundForce;                   // N/A, > 0
  double accel_mass = 0.05;                         // kg, > 0, accelerometer proof mass m2 (chosen)
  double accel_frequency = 100.0;                   // Hz, > 0, accelerometer resonance (chosen)
  double accel_damping = 0.7;                       // 1, > 0, accelerometer damping ratio (chosen)
  double fs = 1000.0;                               // Hz, > 0, default sample rate
};

// Throw UsageError naming the parameter for a non-physical value.
PlantModel MakeHamptonSdof(const HamptonSdofParams& params = {});
PlantModel MakeHamptonTwoMass(const HamptonTwoMassParams& params = {});

// Defaults with overrides applied by name; UsageError for an unknown name, listing the valid ones.
HamptonSdofParams HamptonSdofParamsWithOverrides(const ParamMap& overrides);
HamptonTwoMassParams HamptonTwoMassParamsWithOverrides(const ParamMap& overrides);

}  // namespace vibiso
