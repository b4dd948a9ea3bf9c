// Prints the modes (natural frequency, damping ratio) of every built-in plant, and for
// naval-mount the eigenvalues of G G* at 60 Hz, as Markdown tables. docs/plants.md quotes its
// output; regenerate with
//   cmake --build <build> --target plant_modes && <build>/tests/plant/plant_modes
// (or name plants as arguments to print only their modes).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "vibiso/plant/builtin.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/frequency_response.h"
#include "vibiso/plant/naval_mount.h"
#include "vibiso/plant/uqp.h"

namespace {

void PrintModes(const vibiso::PlantModel& m) {
  const Eigen::VectorXcd eig = m.plant.A.eigenvalues();
  struct Mode {
    double f, zeta;
    bool real;
  };
  std::vector<Mode> modes;
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    if (eig(i).imag() < 0) continue;  // one of each conjugate pair
    const double wn = std::abs(eig(i));
    modes.push_back({wn / (2 * M_PI), wn > 0 ? -eig(i).real() / wn : 0.0, eig(i).imag() == 0});
  }
  std::sort(modes.begin(), modes.end(), [](const Mode& a, const Mode& b) { return a.f < b.f; });
  std::printf("### %s (%ld states)\n\n| # | f_n (Hz) | damping ratio | kind |\n|---|---|---|---|\n",
              m.name.c_str(), static_cast<long>(m.plant.states()));
  int k = 1;
  for (const Mode& md : modes) {
    std::printf("| %d | %.4g | %.4g | %s |\n", k++, md.f, md.zeta, md.real ? "real pole" : "pair");
  }
  std::printf("\n");
}

Eigen::VectorXd GGStarEigenvalues(const Eigen::MatrixXcd& g) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(g * g.adjoint());
  Eigen::VectorXd v = es.eigenvalues().reverse();
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) {  // only the named plants' modes
    for (int i = 1; i < argc; ++i) PrintModes(vibiso::MakeBuiltinPlant(argv[i]));
    return 0;
  }
  for (const auto& info : vibiso::ListBuiltinPlants())
    PrintModes(vibiso::MakeBuiltinPlant(info.name));
  {
    const vibiso::UqpStructure s = vibiso::MakeUqpStructure();
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(s.K_payload,
                                                                        s.M.topLeftCorner(6, 6));
    std::printf(
        "### uqp: payload on a rigid base (undamped, from K_p and M_p)\n\n| # | f_n (Hz) "
        "|\n|---|---|\n");
    for (int i = 0; i < 6; ++i) {
      std::printf("| %d | %.4g |\n", i + 1, std::sqrt(ges.eigenvalues()(i)) / (2 * M_PI));
    }
    std::printf("\n");
  }
  const vibiso::PlantModel nm = vibiso::MakeBuiltinPlant("naval-mount");
  const Eigen::VectorXd ec = GGStarEigenvalues(vibiso::FrequencyResponse(nm.plant, 60.0));
  const Eigen::VectorXd ed = GGStarEigenvalues(
      vibiso::FrequencyResponse(vibiso::DiscretizeZoh(nm.plant, 1.0 / nm.default_fs), 60.0));
  const double table1[] = {607.455, 56.669, 3.351, 0.600, 0.098, 0.004};
  std::printf(
      "### naval-mount: eigenvalues of G G* at 60 Hz\n\n"
      "| # | continuous | discrete (fs = %g Hz) | paper Table 1 (sorted) |\n|---|---|---|---|\n",
      nm.default_fs);
  for (int i = 0; i < ec.size(); ++i) {
    std::printf("| %d | %.4g | %.4g | %.4g |\n", i + 1, ec(i), ed(i), i < 6 ? table1[i] : 0.0);
  }
  std::printf("\nspread (decades): continuous %.3f, discrete %.3f, paper %.3f\n",
              std::log10(ec(0) / ec(ec.size() - 1)), std::log10(ed(0) / ed(ed.size() - 1)),
              std::log10(607.455 / 0.004));
  for (double elevation : {15.0, 24.0, 40.0, 60.0}) {
    const vibiso::PlantModel m =
        vibiso::MakeBuiltinPlant("naval-mount", {{"leg_elevation", elevation}});
    const Eigen::VectorXd e = GGStarEigenvalues(vibiso::FrequencyResponse(m.plant, 60.0));
    std::printf("leg_elevation %g deg: spread %.3f decades (largest %.4g, smallest %.4g)\n",
                elevation, std::log10(e(0) / e(e.size() - 1)), e(0), e(e.size() - 1));
  }
  return 0;
}
