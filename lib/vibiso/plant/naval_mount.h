// naval-mount: the Sheffield / BAE Systems active naval mount (Hatonen et al. 2007, section 4) as
// a 6 x 6 plant, built to be as badly conditioned at 60 Hz as the paper's Table 1.
//
// A rigid raft (mass M, principal inertias Ixx, Iyy, Izz; a 1.0 x 0.7 x 0.2 m plate with its
// machinery) sits on one central elastomeric naval mount and is driven by six electrodynamic
// shakers (Ling 30 N class) in parallel with it. Frame: origin at the raft's centre of mass, x
// along the raft's length, z up. q = [t; theta] (6) of the raft, seated on an inertial base:
//   M q'' + C q' + K q = J^T g_f u + F_w w,     y = H_aa(s) S_a J q''  (collocated accelerometers)
// Mount: diagonal stiffness at its elastic centre r_e = (cg_offset_x, 0, -cg_height) relative
// to the centre of mass, diag(a_x k_z, a_y k_z, k_z, k_z r_x^2, k_z r_y^2, k_z r_z^2) with shear
// ratios a_x, a_y and rocking / torsion radii r_x, r_y, r_z, moved to the centre of mass; k_z
// is then scaled so the lowest undamped mode is mount_resonance (60 Hz, the paper's fundamental
// mount resonance). Elastomer damping C = (eta / w_0) K: stiffness-proportional, equal to a
// hysteretic loss factor eta at w_0 = 2 pi 60 (damping ratio eta / 2 on the fundamental).
// Shakers: six stingers in a hexapod, raft ends in pairs at angles 120 k +- pair_angle on a
// circle of radius top_radius at height attach_height, base ends at 120 k +- (60 - pair_angle) on
// base_radius, the whole footprint stretched by footprint_stretch along x (the raft is long),
// each stinger at leg_elevation above horizontal. J (6 x 6): rows [e_i; p_i x e_i]. The
// elastomer is softer in shear than in compression, so the 60 Hz fundamental is the raft's
// fore-aft sway (x, coupled with pitch through cg_height); lateral sway, bounce, pitch, yaw and
// roll follow at 69-161 Hz and are stiffness-controlled at 60 Hz. Shallow stingers (20 deg) give
// little vertical and rocking authority. Resonant sway, stiffness-controlled rocking and weak
// vertical authority together spread the eigenvalues of G G* at 60 Hz over five decades, as in the
// paper's Table 1.
//
// Inputs u_i: shaker amplifier command (V), force g_f u_i along stinger i, |u| <= rated force /
// g_f. Outputs y_i: accelerometer on the raft at stinger i along its axis (V, sensitivity S_a),
// through a 2nd-order Butterworth anti-aliasing filter at antialias_frequency (so D = 0).
// Disturbance w: machinery on the raft at (machine_x, machine_y, machine_z), three sources
// [F_y (N), F_z (N), M_x (N m)]: a shaft along x, rotating imbalance and torque ripple at 60 Hz
// and harmonics.
// 24 states: q (6: x, y, z m; rx, ry, rz rad), q' (6), then per accelerometer the scaled filter
// states f_i / sigma_i and f_i' / (w_c sigma_i) (see naval_mount.cc).
#pragma once

#include <Eigen/Core>

#include "vibiso/plant/plant_model.h"

namespace vibiso {

// The inertias, mount ratios and radii, loss factor, centre-of-mass offsets and stinger geometry
// below were fitted to Table 1 (the eigenvalues of G G* at 60 Hz, continuous and ZOH at 2400 Hz
// alike, all six within 1 %) by tests/plant/naval_mount_fit.cc:
//   cmake --build build --target naval_mount_fit && build/tests/plant/naval_mount_fit
// starting from the hand-tuned plant of earlier sessions (13-35 % off Table 1) and kept near it
// within physical bounds (see the tool). The mass, the 60 Hz fundamental, the transducer
// constants and fs were not fitted.
struct NavalMountParams {
  double raft_mass = 150.0;             // kg, > 0 (chosen)
  double raft_ixx = 8.709;              // kg m^2, > 0 (fitted; a bare 1.0 x 0.7 x 0.2 m plate: 6.6)
  double raft_iyy = 14.07;              // kg m^2, > 0 (fitted; bare plate 13.0)
  double raft_izz = 20.88;              // kg m^2, > 0 (fitted; bare plate 18.6)
  double mount_resonance = 60.0;        // Hz, > 0, lowest undamped mode (paper: 60 Hz)
  double mount_loss_factor = 0.1353;    // 1, >= 0, elastomer loss factor at 60 Hz (fitted)
  double mount_shear_ratio_x = 0.7838;  // 1, > 0, lateral / vertical stiffness along x
  double mount_shear_ratio_y = 0.9531;  // 1, > 0, along y
  double mount_rocking_radius_x = 0.5096;  // m, > 0: rocking stiffness about x = k_z r^2
  double mount_rocking_radius_y = 0.3625;  // m, > 0: about y
  double mount_torsion_radius = 0.6629;    // m, > 0: about z
  double cg_height = 0.1231;       // m, >= 0, raft centre of mass above the mount's elastic centre
  double cg_offset_x = 0.01109;    // m, any sign, centre of mass ahead of the elastic centre
  double top_radius = 0.265;       // m, > 0, raft ends of the stingers
  double base_radius = 0.4965;     // m, > 0, base ends
  double pair_angle = 16.06;       // deg, (0, 30)
  double leg_elevation = 20.45;    // deg, (0, 90), stinger angle above horizontal
  double attach_height = -0.1025;  // m, any sign, raft ends' height relative to the CoM
  double footprint_stretch = 1.306;         // 1, > 0, x scale of the shaker footprint
  double shaker_force_constant = 20.0;      // N/V, > 0 (Ling 30 N class with its amplifier)
  double shaker_rated_force = 30.0;         // N, > 0 -> actuator_limit = 1.5 V
  double accelerometer_sensitivity = 10.0;  // V/(m/s^2), > 0 (accelerometer + conditioning)
  double antialias_frequency = 800.0;       // Hz, > 0, Butterworth cut-off (fs / 3, chosen)
  double machine_x = 0.30;                  // m, machine (disturbance) position relative to the CoM
  double machine_y = 0.10;                  // m
  double machine_z = 0.15;                  // m
  double fs = 2400.0;                       // Hz, > 0: 40 samples per 60 Hz period
};

struct NavalMountStructure {
  Eigen::MatrixXd J;              // 6 x 6 stinger Jacobian, rows [e_i; p_i x e_i]
  Eigen::MatrixXd M, K, C;        // 6 x 6 raft mass, mount stiffness and damping at the CoM
  Eigen::MatrixXd F_w;            // 6 x 3 generalized force of the machinery sources
  double vertical_stiffness = 0;  // N/m, k_z after scaling to mount_resonance
};

NavalMountStructure MakeNavalMountStructure(const NavalMountParams& params = {});

// Throws UsageError naming the parameter for a non-physical value.
PlantModel MakeNavalMount(const NavalMountParams& params = {});

// Defaults with overrides applied by name; UsageError for an unknown name, listing the valid ones.
NavalMountParams NavalMountParamsWithOverrides(const ParamMap& overrides);

}  // namespace vibiso
