#include "vibiso/plant/uqp.h"

#include <array>
#include <cmath>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/plant/mechanics.h"
#include "vibiso/plant/param_table.h"

namespace vibiso {
namespace {

using plant_internal::kInf;
using plant_internal::PointAlong;
using UqpField = plant_internal::ParamField<UqpParams>;

const std::vector<UqpField>& UqpFields() {
  static const std::vector<UqpField> fields = {
      {"payload_mass", &UqpParams::payload_mass, 0, kInf, true, "kg"},
      {"payload_ixx", &UqpParams::payload_ixx, 0, kInf, true, "kg m^2"},
      {"payload_iyy", &UqpParams::payload_iyy, 0, kInf, true, "kg m^2"},
      {"payload_izz", &UqpParams::payload_izz, 0, kInf, true, "kg m^2"},
      {"cube_edge", &UqpParams::cube_edge, 0, kInf, true, "m"},
      {"strut_stiffness", &UqpParams::strut_stiffness, 0, kInf, true, "N/m"},
      {"strut_damping", &UqpParams::strut_damping, 0, kInf, false, "N s/m"},
      {"piezo_gain", &UqpParams::piezo_gain, 0, kInf, true, "m/V"},
      {"piezo_stroke", &UqpParams::piezo_stroke, 0, kInf, true, "m"},
      {"geophone_frequency", &UqpParams::geophone_frequency, 0, kInf, true, "Hz"},
      {"geophone_damping", &UqpParams::geophone_damping, 0, kInf, true, "1"},
      {"geophone_sensitivity", &UqpParams::geophone_sensitivity, 0, kInf, true, "V/(m/s)"},
      {"bus_mass", &UqpParams::bus_mass, 0, kInf, true, "kg"},
      {"bus_inertia", &UqpParams::bus_inertia, 0, kInf, true, "kg m^2"},
      {"bus_cg_depth", &UqpParams::bus_cg_depth, 0, kInf, true, "m"},
      {"bus_mount_frequency", &UqpParams::bus_mount_frequency, 0, kInf, true, "Hz"},
      {"bus_mount_rocking_frequency", &UqpParams::bus_mount_rocking_frequency, 0, kInf, true, "Hz"},
      {"bus_mount_damping", &UqpParams::bus_mount_damping, 0, kInf, false, "1"},
      {"shaker_moving_mass", &UqpParams::shaker_moving_mass, 0, kInf, true, "kg"},
      {"shaker_frequency", &UqpParams::shaker_frequency, 0, kInf, true, "Hz"},
      {"shaker_damping", &UqpParams::shaker_damping, 0, kInf, false, "1"},
      {"fs", &UqpParams::fs, 0, kInf, true, "Hz"},
  };
  return fields;
}

constexpr int kQ = 13;  // payload (6) + bus (6) + shaker travel (1)

// Shaker mounting on the bus (chosen): on a corner bracket, relative to the bus centre of mass,
// with its axis along the platform's (1, 1, 1) direction so that it excites all six bus DOF.
const Eigen::Vector3d kShakerPosition(0.20, 0.15, -0.10);

struct Geometry {
  std::array<Eigen::Vector3d, 6> e, p, b;  // unit strut axes; payload ends; bus ends (see .h)
};

// Cube corners relative to the centre are (+-1, +-1, +-1) L / 2. The body diagonal (1,1,1) is
// the vertical; the struts are the six edges that avoid its two ends, running from the lower
// corners (one '+') to the upper ones (two '+'), ordered around the hexagon they form.
Geometry CubeGeometry(double L, double bus_cg_depth) {
  const Eigen::Vector3d z = Eigen::Vector3d(1, 1, 1).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d(1, -1, 0).normalized();
  Eigen::Matrix3d R;  // cube frame -> platform frame
  R.row(0) = x.transpose();
  R.row(1) = z.cross(x).transpose();
  R.row(2) = z.transpose();
  const Eigen::Vector3d up1(1, 1, -1), up2(1, -1, 1), up3(-1, 1, 1);
  const Eigen::Vector3d lo1(1, -1, -1), lo2(-1, 1, -1), lo3(-1, -1, 1);
  const std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, 6> edges = {
      {{lo1, up1}, {lo1, up2}, {lo3, up2}, {lo3, up3}, {lo2, up3}, {lo2, up1}}};
  const Eigen::Vector3d bus_cg(0, 0, -bus_cg_depth);
  Geometry g;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d lower = R * edges[i].first * (L / 2);
    const Eigen::Vector3d upper = R * edges[i].second * (L / 2);
    g.e[i] = (upper - lower).normalized();
    g.p[i] = upper;
    g.b[i] = lower - bus_cg;
  }
  return g;
}

}  // namespace

UqpParams UqpParamsWithOverrides(const ParamMap& overrides) {
  return plant_internal::ApplyOverrides("uqp", UqpFields(), UqpParams{}, overrides);
}

UqpStructure MakeUqpStructure(const UqpParams& p) {
  plant_internal::ValidateParams("uqp", UqpFields(), p);
  const Geometry g = CubeGeometry(p.cube_edge, p.bus_cg_depth);
  const double k = p.strut_stiffness, c = p.strut_damping;

  UqpStructure s;
  s.M = Eigen::MatrixXd::Zero(kQ, kQ);
  s.M.diagonal() << p.payload_mass, p.payload_mass, p.payload_mass, p.payload_ixx, p.payload_iyy,
      p.payload_izz, p.bus_mass, p.bus_mass, p.bus_mass, p.bus_inertia, p.bus_inertia,
      p.bus_inertia, p.shaker_moving_mass;
  s.K = Eigen::MatrixXd::Zero(kQ, kQ);
  s.C = Eigen::MatrixXd::Zero(kQ, kQ);
  s.F_u = Eigen::MatrixXd::Zero(kQ, 6);
  s.J.resize(6, 6);
  for (int i = 0; i < 6; ++i) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(kQ);
    a.segment<6>(0) = PointAlong(g.e[i], g.p[i]);
    a.segment<6>(6) = -PointAlong(g.e[i], g.b[i]);
    s.J.row(i) = a.segment<6>(0).transpose();
    s.K += k * a * a.transpose();
    s.C += c * a * a.transpose();
    // The stack's free extension delta = g u pushes payload and bus apart with force k delta.
    s.F_u.col(i) = k * p.piezo_gain * a;
  }
  s.K_payload = k * s.J.transpose() * s.J;

  // Rubber feet: decoupled springs at the bus centre of mass (stated simplification).
  const double wt = 2 * M_PI * p.bus_mount_frequency, wr = 2 * M_PI * p.bus_mount_rocking_frequency;
  for (int j = 0; j < 3; ++j) {
    s.K(6 + j, 6 + j) += p.bus_mass * wt * wt;
    s.C(6 + j, 6 + j) += 2 * p.bus_mount_damping * p.bus_mass * wt;
    s.K(9 + j, 9 + j) += p.bus_inertia * wr * wr;
    s.C(9 + j, 9 + j) += 2 * p.bus_mount_damping * p.bus_inertia * wr;
  }

  // Shaker: moving mass on its suspension against the bus point r_s, travel s along n.
  const Eigen::Vector3d n = Eigen::Vector3d(1, 1, 1).normalized();
  Eigen::VectorXd as = Eigen::VectorXd::Zero(kQ);
  as.segment<6>(6) = -PointAlong(n, kShakerPosition);
  as(12) = 1.0;
  const double ws = 2 * M_PI * p.shaker_frequency;
  s.K += p.shaker_moving_mass * ws * ws * as * as.transpose();
  s.C += 2 * p.shaker_damping * p.shaker_moving_mass * ws * as * as.transpose();
  s.F_w = as;
  return s;
}

PlantModel MakeUqp(const UqpParams& p) {
  const UqpStructure s = MakeUqpStructure(p);
  const plant_internal::FirstOrder mech = plant_internal::ToFirstOrder(s.M, s.K, s.C, s.F_u, s.F_w);
  constexpr int kMech = 2 * kQ, kStates = kMech + 12;

  // Geophone i: states z_i, z_i' at kMech + 2i. Its case acceleration is J_i times the payload
  // rows of q'' (rows kQ .. kQ + 5 of the mechanical model).
  const double wg = 2 * M_PI * p.geophone_frequency, zg = p.geophone_damping;
  const Eigen::MatrixXd acc_A = s.J * mech.A.block(kQ, 0, 6, kMech);
  const Eigen::MatrixXd acc_B = s.J * mech.B.middleRows(kQ, 6);
  const Eigen::MatrixXd acc_W = s.J * mech.Bw.middleRows(kQ, 6);

  PlantModel model = plant_internal::WithSensorStates(mech, kStates - kMech, 6);
  StateSpace& ss = model.plant;
  for (int i = 0; i < 6; ++i) {
    const int r = kMech + 2 * i;
    ss.A(r, r + 1) = 1.0;
    ss.A(r + 1, r) = -wg * wg;
    ss.A(r + 1, r + 1) = -2 * zg * wg;
    ss.A.block(r + 1, 0, 1, kMech) = -acc_A.row(i);
    ss.B.row(r + 1) = -acc_B.row(i);
    model.Bw.row(r + 1) = -acc_W.row(i);
    ss.C(i, r + 1) = -p.geophone_sensitivity;
  }

  const char* dof[] = {"x", "y", "z", "rx", "ry", "rz"};
  for (const char* body : {"payload", "bus"}) {
    for (const char* d : dof) ss.state_names.push_back(std::string(body) + "_" + d);
  }
  ss.state_names.push_back("shaker_travel");
  for (int j = 0; j < kQ; ++j) ss.state_names.push_back(ss.state_names[j] + "_rate");
  for (int i = 1; i <= 6; ++i) {
    ss.state_names.push_back("geophone" + std::to_string(i) + "_z");
    ss.state_names.push_back("geophone" + std::to_string(i) + "_z_rate");
    ss.input_names.push_back("strut" + std::to_string(i) + "_piezo");
    ss.output_names.push_back("strut" + std::to_string(i) + "_geophone");
  }
  ss.input_units.assign(6, "V");
  ss.output_units.assign(6, "V");
  model.disturbance_names = {"shaker_force"};
  model.disturbance_units = {"N"};
  model.name = "uqp";
  model.description =
      "Ultra Quiet Platform (Agrawal & Chen 2004): cubic Stewart platform with six piezo struts "
      "(input: amplifier command, V, " +
      ShortNumber(p.piezo_gain * 1e6) +
      " um/V) carrying a rigid payload on a spacecraft-bus mockup; outputs are the six strut "
      "geophones (GS-11D-like, " +
      ShortNumber(p.geophone_sensitivity) + " V/(m/s), " + ShortNumber(p.geophone_frequency) +
      " Hz); disturbance is the bass shaker's coil force on the bus (N, 89 N peak, ~40 Hz "
      "resonance). Units SI; see docs/plants.md.";
  model.default_fs = p.fs;
  model.actuator_limit = p.piezo_stroke / (2 * p.piezo_gain);
  model.parameters = plant_internal::ParamsToMap(UqpFields(), p);
  return model;
}

}  // namespace vibiso
