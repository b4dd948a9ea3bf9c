// Fits the naval-mount plant's free parameters to Hatonen et al. 2007, Table 1: the eigenvalues of
// G G* at 60 Hz (continuous G(j 2 pi 60), as naval_mount_test.cc checks them) against the paper's
// 607.455, 56.669, 3.351, 0.600, 0.098, 0.004 (sorted; the paper prints l_5 = 0.004 before
// l_6 = 0.098). Not a test; run by hand:
//   cmake --build <build> --target naval_mount_fit && <build>/tests/plant/naval_mount_fit
// It starts from the hand-tuned plant of sessions before 15 and prints the fitted values as
// C++ initialisers for lib/vibiso/plant/naval_mount.h (rounded to 4 significant digits, then
// re-evaluated: the printed table is for the rounded values that the header holds).
//
// Residuals: log(lambda_i / table_i) for i = 1..6 (each eigenvalue's relative error, the
// spread's five decades weighted alike), plus a penalty keeping the second mode above 65 Hz (the
// 60 Hz fore-aft sway must stay the fundamental, naval_mount_test.cc). Parameters move within
// physical bounds (Ceres box constraints): inertias of a 150 kg raft with machinery, elastomer
// ratios and radii of a compact mount, a loss factor of a rubber, a hexapod that fits under the
// raft. mount_resonance (60 Hz, the paper's), the raft's mass, the shakers' and accelerometers'
// constants and fs stay as they are.
#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "vibiso/plant/c2d.h"
#include "vibiso/plant/frequency_response.h"
#include "vibiso/plant/naval_mount.h"

namespace {

using vibiso::NavalMountParams;

constexpr double kTable1Sorted[] = {607.455, 56.669, 3.351, 0.600, 0.098, 0.004};
constexpr int kEig = 6;

struct FreeParam {
  const char* name;
  double NavalMountParams::*member;
  double tuned;  // the hand-tuned value of sessions before 15: the fit's start
  double lower, upper;
};

// The bounds: what a 1.0 x 0.7 x 0.2 m raft of 150 kg with machinery on one elastomeric mount
// and six 30 N shakers can physically be.
const std::vector<FreeParam>& FreeParams() {
  static const std::vector<FreeParam> p = {
      {"raft_ixx", &NavalMountParams::raft_ixx, 6.6, 3.0, 30.0},
      {"raft_iyy", &NavalMountParams::raft_iyy, 13.0, 5.0, 40.0},
      {"raft_izz", &NavalMountParams::raft_izz, 18.6, 8.0, 50.0},
      {"mount_loss_factor", &NavalMountParams::mount_loss_factor, 0.15, 0.05, 0.3},
      {"mount_shear_ratio_x", &NavalMountParams::mount_shear_ratio_x, 0.75, 0.2, 2.0},
      {"mount_shear_ratio_y", &NavalMountParams::mount_shear_ratio_y, 0.85, 0.2, 2.0},
      {"mount_rocking_radius_x", &NavalMountParams::mount_rocking_radius_x, 0.77, 0.1, 1.5},
      {"mount_rocking_radius_y", &NavalMountParams::mount_rocking_radius_y, 0.45, 0.1, 1.5},
      {"mount_torsion_radius", &NavalMountParams::mount_torsion_radius, 0.74, 0.1, 1.5},
      {"cg_height", &NavalMountParams::cg_height, 0.25, 0.0, 0.5},
      {"cg_offset_x", &NavalMountParams::cg_offset_x, 0.04, -0.2, 0.2},
      {"top_radius", &NavalMountParams::top_radius, 0.32, 0.15, 0.5},
      {"base_radius", &NavalMountParams::base_radius, 0.47, 0.2, 0.7},
      {"pair_angle", &NavalMountParams::pair_angle, 15.0, 5.0, 25.0},  // deg
      {"leg_elevation", &NavalMountParams::leg_elevation, 24.0, 10.0, 60.0},
      {"attach_height", &NavalMountParams::attach_height, -0.075, -0.2, 0.1},
      {"footprint_stretch", &NavalMountParams::footprint_stretch, 1.3, 1.0, 1.6},
  };
  return p;
}

NavalMountParams WithValues(const double* x) {
  NavalMountParams p;  // the fixed parameters at their defaults
  for (size_t i = 0; i < FreeParams().size(); ++i) p.*(FreeParams()[i].member) = x[i];
  return p;
}

Eigen::VectorXd GGStar(const vibiso::StateSpace& sys) {
  const Eigen::MatrixXcd g = vibiso::FrequencyResponse(sys, 60.0);
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>(g * g.adjoint()).eigenvalues().reverse();
}

double SecondModeHz(const NavalMountParams& p) {
  const vibiso::NavalMountStructure s = vibiso::MakeNavalMountStructure(p);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(s.K, s.M,
                                                                      Eigen::EigenvaluesOnly);
  return std::sqrt(ges.eigenvalues()(1)) / (2 * M_PI);
}

// Residuals: 6 continuous + 6 discrete eigenvalue errors, the mode penalty, the inertia
// ordering penalty, and the weak pull of each parameter toward its hand-tuned value.
constexpr int kResiduals = 2 * kEig + 2;
// Weight of the pull toward the hand-tuned plant, per unit log-change (or per bound-range for
// signed and angular parameters): small against the Table 1 residuals, so it only chooses among
// the many parameter sets that match Table 1 (17 parameters, 6 targets) the one closest to the
// hand-tuned plant instead of one at a bound.
constexpr double kPriorWeight = 0.02;

struct Table1Cost {
  bool operator()(const double* const* blocks, double* r) const {
    const double* x = blocks[0];
    const NavalMountParams p = WithValues(x);
    const vibiso::PlantModel m = vibiso::MakeNavalMount(p);
    const Eigen::VectorXd ec = GGStar(m.plant);
    const Eigen::VectorXd ed = GGStar(vibiso::DiscretizeZoh(m.plant, 1.0 / m.default_fs));
    for (int i = 0; i < kEig; ++i) {
      r[i] = std::log(ec(i) / kTable1Sorted[i]);
      r[kEig + i] = std::log(ed(i) / kTable1Sorted[i]);
    }
    r[2 * kEig] = 10.0 * std::max(0.0, std::log(66.0 / SecondModeHz(p)));
    // A flat raft (1.0 x 0.7 x 0.2 m) has its largest inertia about the vertical.
    r[2 * kEig + 1] = 10.0 * std::max(0.0, std::log(std::max(p.raft_ixx, p.raft_iyy) / p.raft_izz));
    for (size_t i = 0; i < FreeParams().size(); ++i) {
      const FreeParam& f = FreeParams()[i];
      r[kResiduals + i] = kPriorWeight * (f.lower > 0 ? std::log(x[i] / f.tuned)
                                                      : (x[i] - f.tuned) / (f.upper - f.lower));
    }
    return true;
  }
};

double RoundTo4(double v) {
  if (v == 0) return 0;
  const double scale = std::pow(10.0, 3 - std::floor(std::log10(std::abs(v))));
  return std::round(v * scale) / scale;
}

void Print(const char* what, const NavalMountParams& p) {
  const vibiso::PlantModel m = vibiso::MakeNavalMount(p);
  const Eigen::VectorXd ec = GGStar(m.plant);
  const Eigen::VectorXd ed = GGStar(vibiso::DiscretizeZoh(m.plant, 1.0 / m.default_fs));
  std::printf("%s: second mode %.1f Hz\n| # | continuous | off | discrete | off | Table 1 |\n",
              what, SecondModeHz(p));
  for (int i = 0; i < kEig; ++i) {
    std::printf("| %d | %.4g | %+.1f %% | %.4g | %+.1f %% | %.4g |\n", i + 1, ec(i),
                100 * (ec(i) / kTable1Sorted[i] - 1), ed(i), 100 * (ed(i) / kTable1Sorted[i] - 1),
                kTable1Sorted[i]);
  }
}

}  // namespace

int main() {
  const std::vector<FreeParam>& fp = FreeParams();
  std::vector<double> x(fp.size());
  for (size_t i = 0; i < fp.size(); ++i) x[i] = fp[i].tuned;
  Print("start (hand-tuned)", WithValues(x.data()));

  ceres::Problem problem;
  auto* dyn = new ceres::DynamicNumericDiffCostFunction<Table1Cost, ceres::CENTRAL>(new Table1Cost);
  dyn->AddParameterBlock(static_cast<int>(fp.size()));
  dyn->SetNumResiduals(kResiduals + static_cast<int>(fp.size()));
  problem.AddResidualBlock(dyn, nullptr, x.data());
  for (size_t i = 0; i < fp.size(); ++i) {
    problem.SetParameterLowerBound(x.data(), static_cast<int>(i), fp[i].lower);
    problem.SetParameterUpperBound(x.data(), static_cast<int>(i), fp[i].upper);
  }
  ceres::Solver::Options options;
  options.max_num_iterations = 500;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  std::printf("%s\n", summary.BriefReport().c_str());

  std::vector<double> rounded(x.size());
  for (size_t i = 0; i < x.size(); ++i) rounded[i] = RoundTo4(x[i]);
  Print("fitted", WithValues(x.data()));
  Print("fitted, rounded to 4 digits", WithValues(rounded.data()));
  for (size_t i = 0; i < fp.size(); ++i) {
    std::printf("  %s = %.4g  (bounds %g .. %g)\n", fp[i].name, rounded[i], fp[i].lower,
                fp[i].upper);
  }
  return 0;
}
