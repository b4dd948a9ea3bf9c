#include "vibiso/plant/naval_mount.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/plant/mechanics.h"
#include "vibiso/plant/param_table.h"

namespace vibiso {
namespace {

using plant_internal::kInf;
using plant_internal::PointAlong;
using P = NavalMountParams;
using NavalMountField = plant_internal::ParamField<P>;

const std::vector<NavalMountField>& NavalMountFields() {
  static const std::vector<NavalMountField> fields = {
      {"raft_mass", &P::raft_mass, 0, kInf, true, "kg"},
      {"raft_ixx", &P::raft_ixx, 0, kInf, true, "kg m^2"},
      {"raft_iyy", &P::raft_iyy, 0, kInf, true, "kg m^2"},
      {"raft_izz", &P::raft_izz, 0, kInf, true, "kg m^2"},
      {"mount_resonance", &P::mount_resonance, 0, kInf, true, "Hz"},
      {"mount_loss_factor", &P::mount_loss_factor, 0, kInf, false, "1"},
      {"mount_shear_ratio_x", &P::mount_shear_ratio_x, 0, kInf, true, "1"},
      {"mount_shear_ratio_y", &P::mount_shear_ratio_y, 0, kInf, true, "1"},
      {"mount_rocking_radius_x", &P::mount_rocking_radius_x, 0, kInf, true, "m"},
      {"mount_rocking_radius_y", &P::mount_rocking_radius_y, 0, kInf, true, "m"},
      {"mount_torsion_radius", &P::mount_torsion_radius, 0, kInf, true, "m"},
      {"cg_height", &P::cg_height, 0, kInf, false, "m"},
      {"cg_offset_x", &P::cg_offset_x, -kInf, kInf, false, "m"},
      {"top_radius", &P::top_radius, 0, kInf, true, "m"},
      {"base_radius", &P::base_radius, 0, kInf, true, "m"},
      {"pair_angle", &P::pair_angle, 0, 29.999, true, "deg"},
      {"leg_elevation", &P::leg_elevation, 0, 89.999, true, "deg"},
      {"attach_height", &P::attach_height, -kInf, kInf, false, "m"},
      {"footprint_stretch", &P::footprint_stretch, 0, kInf, true, "1"},
      {"shaker_force_constant", &P::shaker_force_constant, 0, kInf, true, "N/V"},
      {"shaker_rated_force", &P::shaker_rated_force, 0, kInf, true, "N"},
      {"accelerometer_sensitivity", &P::accelerometer_sensitivity, 0, kInf, true, "V/(m/s^2)"},
      {"antialias_frequency", &P::antialias_frequency, 0, kInf, true, "Hz"},
      {"machine_x", &P::machine_x, -kInf, kInf, false, "m"},
      {"machine_y", &P::machine_y, -kInf, kInf, false, "m"},
      {"machine_z", &P::machine_z, -kInf, kInf, false, "m"},
      {"fs", &P::fs, 0, kInf, true, "Hz"},
  };
  return fields;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d s;
  s << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return s;
}

}  // namespace

NavalMountParams NavalMountParamsWithOverrides(const ParamMap& overrides) {
  return plant_internal::ApplyOverrides("naval-mount", NavalMountFields(), P{}, overrides);
}

NavalMountStructure MakeNavalMountStructure(const P& p) {
  plant_internal::ValidateParams("naval-mount", NavalMountFields(), p);
  NavalMountStructure s;
  s.M = Eigen::MatrixXd::Zero(6, 6);
  s.M.diagonal() << p.raft_mass, p.raft_mass, p.raft_mass, p.raft_ixx, p.raft_iyy, p.raft_izz;

  // Mount stiffness per unit k_z at the elastic centre, moved to the centre of mass: the elastic
  // centre moves by t + theta x r_e = T q.
  Eigen::Matrix<double, 6, 1> unit_stiffness;
  unit_stiffness << p.mount_shear_ratio_x, p.mount_shear_ratio_y, 1.0,
      p.mount_rocking_radius_x * p.mount_rocking_radius_x,
      p.mount_rocking_radius_y * p.mount_rocking_radius_y,
      p.mount_torsion_radius * p.mount_torsion_radius;
  Eigen::Matrix<double, 6, 6> T = Eigen::Matrix<double, 6, 6>::Identity();
  T.topRightCorner<3, 3>() = -Skew(Eigen::Vector3d(p.cg_offset_x, 0.0, -p.cg_height));
  const Eigen::MatrixXd K1 = T.transpose() * unit_stiffness.asDiagonal() * T;

  // Scale k_z so that the lowest undamped mode sits at mount_resonance: K is linear in k_z.
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(K1, s.M,
                                                                      Eigen::EigenvaluesOnly);
  const double w0 = 2 * M_PI * p.mount_resonance;
  s.vertical_stiffness = w0 * w0 / ges.eigenvalues().minCoeff();
  s.K = s.vertical_stiffness * K1;
  s.C = (p.mount_loss_factor / w0) * s.K;

  const double pair = p.pair_angle * M_PI / 180, elev = p.leg_elevation * M_PI / 180;
  s.J.resize(6, 6);
  int row = 0;
  for (int k = 0; k < 3; ++k) {
    for (int sign : {+1, -1}) {
      const double phi_t = 2 * M_PI * k / 3 + sign * pair;
      const double phi_b = 2 * M_PI * k / 3 + sign * (M_PI / 3 - pair);
      const Eigen::Vector3d top(p.footprint_stretch * p.top_radius * std::cos(phi_t),
                                p.top_radius * std::sin(phi_t), p.attach_height);
      const Eigen::Vector2d base_xy(p.footprint_stretch * p.base_radius * std::cos(phi_b),
                                    p.base_radius * std::sin(phi_b));
      const double run = (top.head<2>() - base_xy).norm();
      const Eigen::Vector3d base(base_xy.x(), base_xy.y(), p.attach_height - run * std::tan(elev));
      s.J.row(row++) = PointAlong((top - base).normalized(), top).transpose();
    }
  }

  const Eigen::Vector3d rm(p.machine_x, p.machine_y, p.machine_z);
  s.F_w = Eigen::MatrixXd::Zero(6, 3);
  s.F_w.col(0) = PointAlong(Eigen::Vector3d::UnitY(), rm);
  s.F_w.col(1) = PointAlong(Eigen::Vector3d::UnitZ(), rm);
  s.F_w(3, 2) = 1.0;  // pure moment about x
  return s;
}

PlantModel MakeNavalMount(const P& p) {
  const NavalMountStructure s = MakeNavalMountStructure(p);
  const Eigen::MatrixXd Fu = p.shaker_force_constant * s.J.transpose();
  const plant_internal::FirstOrder mech = plant_internal::ToFirstOrder(s.M, s.K, s.C, Fu, s.F_w);

  // Accelerometer i reads a_i = S_a J_i q'' (q'' is the lower half of x' = A x + B u + Bw w)
  // through its anti-aliasing filter, a 2nd-order Butterworth: f_i'' + sqrt(2) w_c f_i' + w_c^2 f_i
  // = w_c^2 a_i, y_i = f_i. The filter makes the plant strictly proper, as a sampled system is.
  const Eigen::MatrixXd SJ = p.accelerometer_sensitivity * s.J;
  const Eigen::MatrixXd raw_A = SJ * mech.A.bottomRows(6);
  const Eigen::MatrixXd raw_B = SJ * mech.B.bottomRows(6);
  const Eigen::MatrixXd raw_W = SJ * mech.Bw.bottomRows(6);
  const double wc = 2 * M_PI * p.antialias_frequency;
  constexpr int kMech = 12, kStates = 24;

  PlantModel model = plant_internal::WithSensorStates(mech, kStates - kMech, 6);
  StateSpace& ss = model.plant;
  for (int i = 0; i < 6; ++i) {
    const int r = kMech + 2 * i;
    const double sigma = std::max(1.0, raw_A.row(i).cwiseAbs().maxCoeff());
    ss.A(r, r + 1) = wc;
    ss.A(r + 1, r) = -wc;
    ss.A(r + 1, r + 1) = -std::sqrt(2.0) * wc;
    ss.A.block(r + 1, 0, 1, kMech) = (wc / sigma) * raw_A.row(i);
    ss.B.row(r + 1) = (wc / sigma) * raw_B.row(i);
    model.Bw.row(r + 1) = (wc / sigma) * raw_W.row(i);
    ss.C(i, r) = sigma;
  }

  const char* dof[] = {"x", "y", "z", "rx", "ry", "rz"};
  for (const char* d : dof) ss.state_names.push_back(std::string("raft_") + d);
  for (const char* d : dof) ss.state_names.push_back(std::string("raft_") + d + "_rate");
  for (int i = 1; i <= 6; ++i) {
    ss.state_names.push_back("accel" + std::to_string(i) + "_filter_scaled");
    ss.state_names.push_back("accel" + std::to_string(i) + "_filter_rate_scaled");
  }
  for (int i = 1; i <= 6; ++i) {
    ss.input_names.push_back("shaker" + std::to_string(i));
    ss.output_names.push_back("accel" + std::to_string(i));
  }
  ss.input_units.assign(6, "V");
  ss.output_units.assign(6, "V");
  model.disturbance_names = {"machine_force_y", "machine_force_z", "machine_moment_x"};
  model.disturbance_units = {"N", "N", "N m"};
  model.name = "naval-mount";
  model.description =
      "Active naval mount (Hatonen et al. 2007): a " + ShortNumber(p.raft_mass) +
      " kg raft on an elastomeric mount with its fundamental resonance at " +
      ShortNumber(p.mount_resonance) +
      " Hz, six electrodynamic shakers in a shallow hexapod (input: amplifier command, V, " +
      ShortNumber(p.shaker_force_constant) +
      " N/V) and six collocated accelerometers along the stingers (V, " +
      ShortNumber(p.accelerometer_sensitivity) +
      " V/(m/s^2)); disturbance is machinery force/moment on the raft. Badly conditioned at "
      "60 Hz like the paper's Table 1; see docs/plants.md.";
  model.default_fs = p.fs;
  model.actuator_limit = p.shaker_rated_force / p.shaker_force_constant;
  model.parameters = plant_internal::ParamsToMap(NavalMountFields(), p);
  return model;
}

}  // namespace vibiso
