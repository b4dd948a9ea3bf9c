#include "vibiso/control/lq/lq_table1.h"

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>

#include "vibiso/control/lq/lq_preview.h"

namespace vibiso {
namespace {

constexpr std::array<double, 5> kWeights = {0.01, 0.1, 1.0, 10.0, 100.0};

// Table I of NASA TM-105673 (last page), as printed: one value per (W3 block, W11 row), the same
// across the five W22 columns (the table draws an arrow across each row). The OCR labels some
// row headers W22; they are W11. Indexed [W3][W11] over kWeights.
constexpr double kPrinted[5][5] = {
    {5.989229e-2, 1.897025e-2, 5.999892e-3, 1.897363e-3, 5.999999e-4},  // W3 = 0.01
    {1.864109e-1, 5.989229e-2, 1.897025e-2, 5.999892e-3, 1.897363e-3},  // W3 = 0.1
    {5.144958e-1, 1.864109e-1, 5.989229e-2, 1.897025e-2, 5.999892e-3},  // W3 = 1
    {8.846517e-1, 5.144958e-1, 1.864109e-1, 5.989229e-2, 1.897025e-2},  // W3 = 10
    {9.863939e-1, 8.846517e-1, 5.144958e-1, 1.864109e-1, 5.989229e-2},  // W3 = 100
};

int WeightIndex(double w) {
  for (std::size_t i = 0; i < kWeights.size(); ++i) {
    if (std::abs(w - kWeights[i]) <= 1e-12 * kWeights[i]) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

double Table1PrintedValue(double w3, double w11) {
  const int i = WeightIndex(w3), j = WeightIndex(w11);
  if (i < 0 || j < 0) return std::numeric_limits<double>::quiet_NaN();
  return kPrinted[i][j];
}

double DcGainReductionClosedForm(double stiffness, double alpha, double w11, double w3) {
  const double ratio = alpha / stiffness;
  return 1.0 / std::sqrt(1.0 + ratio * ratio * w11 / w3);
}

std::vector<Table1Entry> ReproduceTable1() {
  const double m = kTable1MassSlug, k = kTable1Stiffness, c = kTable1Damping, a = kTable1Alpha;
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -k / m, -c / m;
  const Eigen::Vector2d B(0.0, -a / m);
  const Eigen::Vector2d e(0.0, 1.0);       // f = [0; (k d + c d') / m]
  const Eigen::RowVector2d row(1.0, 0.0);  // experiment position x1

  std::vector<Table1Entry> table;
  table.reserve(kWeights.size() * kWeights.size() * kWeights.size());
  for (double w3 : kWeights) {
    for (double w11 : kWeights) {
      for (double w22 : kWeights) {
        const Eigen::Matrix2d W1 = Eigen::Vector2d(w11, w22).asDiagonal();
        const Eigen::Matrix<double, 1, 1> W3(w3);
        const LqPreviewDesign design = DesignLqPreview(A, B, W1, W3);
        table.push_back(
            {w3, w11, w22, DcGainReduction(design, e, row), Table1PrintedValue(w3, w11)});
      }
    }
  }
  return table;
}

}  // namespace vibiso
