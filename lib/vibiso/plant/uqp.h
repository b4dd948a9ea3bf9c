// uqp: the NPS Ultra Quiet Platform (Agrawal & Chen 2004, section 2) as a 6 x 6 plant.
//
// A cubic Stewart platform: six piezo struts lie on six edges of a cube of edge L whose body
// diagonal is vertical (three orthogonal pairs). Platform frame: origin at the cube centre, z
// along the body diagonal (up). The payload is a rigid body (mass m, principal inertias Ixx, Iyy,
// Izz in the platform frame) with its centre of mass at the cube centre; the struts' lower ends
// sit on a spacecraft-bus mockup, itself a rigid body on soft rubber mounts to the (inertial)
// optical table; a bass shaker (moving-mass inertial actuator) on the bus is the disturbance.
//
// Strut i (unit vector e_i from its bus end b_i to its payload end p_i) is a piezo stack of free
// extension delta_i = g u_i in series with an elastic element k, with structural damping c across
// the strut. With q = [payload t, theta (6); bus t, theta (6); shaker moving-mass travel s (1)]:
//   M q'' + C q' + K q = F_u u + F_w w,
//   elongation_i = a_i^T q,  a_i = [e_i; p_i x e_i; -e_i; -b_i x e_i; 0]  (payload rows = J),
//   K = sum_i k a_i a_i^T + K_mount + k_s a_s a_s^T,  C likewise,  F_u = k g [a_1 .. a_6],
//   F_w = a_s (coil force w pushes the moving mass along n and the bus at r_s the other way).
// For the payload alone K_p = k J^T J = diag(2k, 2k, 2k, k L^2 / 2, k L^2 / 2, 2 k L^2): the
// cube-corner geometry decouples translation and rotation (docs/plants.md derives it).
//
// Sensors: a GS-11D-like geophone at each strut's payload end, axis along e_i, measuring the
// absolute velocity v_i = J_i [t'; theta'] through its own suspension (natural frequency f_g,
// damping zeta_g): z_i'' + 2 zeta_g w_g z_i' + w_g^2 z_i = -v_i',  y_i = -S z_i'  (V), so
// y_i / v_i = S s^2 / (s^2 + 2 zeta_g w_g s + w_g^2): S above f_g, zero at DC.
//
// Inputs u_i: amplifier command for strut i (V), |u| <= piezo_stroke / (2 piezo_gain) = 10 V.
// Output y_i: geophone i voltage (V). Disturbance w: shaker coil force (N; the AST-1B-4 peaks at
// 89 N). 38 states: q (13), q' (13), geophone z_i, z_i' (12); names in plant.state_names.
#pragma once

#include <Eigen/Core>

#include "vibiso/plant/plant_model.h"

namespace vibiso {

struct UqpParams {
  // Payload: a 15 kg imaging-payload mockup, 0.4 x 0.4 x 0.2 m box (chosen).
  double payload_mass = 15.0;  // kg, > 0
  double payload_ixx = 0.25;   // kg m^2, > 0, about platform x through the cube centre
  double payload_iyy = 0.25;   // kg m^2, > 0
  double payload_izz = 0.40;   // kg m^2, > 0, about the vertical (cube body diagonal)
  double cube_edge = 0.20;     // m, > 0: strut length L (chosen, desk-size platform)
  // Strut: flexure-dominated axial stiffness (a bare piezo stack is ~1e7-1e8 N/m; the flexure
  // joints in series set the suspension modes in the tens of Hz) and structural damping.
  double strut_stiffness = 2.0e5;  // N/m, > 0
  double strut_damping = 50.0;     // N s/m, >= 0 (about 2-3 % on the suspension modes)
  double piezo_gain = 2.5e-6;      // m/V of amplifier command, > 0 (+-10 V -> +-25 um)
  double piezo_stroke = 50e-6;     // m, > 0, peak-to-peak stroke (paper: 50 um)
  // Geophone (GS-11D-like; sensitivity from the paper: 0.32 V/(cm/s)).
  double geophone_frequency = 4.5;   // Hz, > 0
  double geophone_damping = 0.34;    // 1, > 0 (open-circuit damping of a 4.5 Hz geophone)
  double geophone_sensitivity = 32;  // V/(m/s), > 0
  // Spacecraft-bus mockup on rubber feet (chosen: 50 kg, 0.5 m box, feet modes near 8-12 Hz).
  double bus_mass = 50.0;            // kg, > 0
  double bus_inertia = 2.1;          // kg m^2, > 0, each principal axis
  double bus_cg_depth = 0.35;        // m, > 0, bus centre of mass below the cube centre
  double bus_mount_frequency = 8.0;  // Hz, > 0, translational mount frequency of the bare bus
  double bus_mount_rocking_frequency = 12.0;  // Hz, > 0, rotational
  double bus_mount_damping = 0.05;            // 1, >= 0, damping ratio of the rubber feet
  // Shaker (AST-1B-4 bass shaker: resonance ~40 Hz from the paper; moving mass chosen).
  double shaker_moving_mass = 0.5;  // kg, > 0
  double shaker_frequency = 40.0;   // Hz, > 0
  double shaker_damping = 0.2;      // 1, >= 0
  double fs = 2000.0;               // Hz, > 0, default sample rate (dSPACE DS1003-era loop)
};

// The mechanical matrices behind the plant (for tests and docs).
struct UqpStructure {
  Eigen::MatrixXd J;          // 6 x 6 strut Jacobian: elongation rates = J [t'; theta'] (payload)
  Eigen::MatrixXd K_payload;  // 6 x 6 = k J^T J, payload on a rigid base, N/m and N m/rad
  Eigen::MatrixXd M, K, C;    // 13 x 13 over q = [payload (6), bus (6), shaker travel (1)]
  Eigen::MatrixXd F_u;        // 13 x 6, generalized force per volt of command
  Eigen::MatrixXd F_w;        // 13 x 1, generalized force per newton of shaker coil force
};

UqpStructure MakeUqpStructure(const UqpParams& params = {});

// Throws UsageError naming the parameter for a non-physical value.
PlantModel MakeUqp(const UqpParams& params = {});

// Defaults with overrides applied by name (the field names above); UsageError for an unknown
// name, listing the valid ones.
UqpParams UqpParamsWithOverrides(const ParamMap& overrides);

}  // namespace vibiso
