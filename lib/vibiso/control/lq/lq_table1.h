// Table I of Hampton et al. 1992 (NASA TM-105673): the factor by which the DC closed-loop gain
// of the single-mass isolator falls when the proportional preview term Kf_0 (eq. 41) is added
// to LQR feedback, for W3, W11, W22 each over {0.01, 0.1, 1, 10, 100}.
//
// Model 1 (eq. 3, absolute states x1 = x (ft), x2 = x' (ft/s), u = i (A)) in the paper's units:
//   x' = [0 1; -k/m -c/m] x + [0; -alpha/m] u + [0; 1] f2,   f2 = (k d + c d') / m
// m = 100 lbm = 100 / 32.174049 slug, k = 0.3 lbf/ft, c = 0.000622 lbf s/ft, alpha = 5 lbf/A,
// W1 = diag(W11, W22) (per ft^2, per (ft/s)^2), W3 per A^2. Output x1; the experiment
// acceleration s^2 X1(s) has the same ratio with / without preview at every frequency.
//
// Closed form (docs/algorithms.md, "Table I"): for a constant f2, LQR alone settles at
// x1 = m f2 / k_lqr with the closed-loop stiffness k_lqr = sqrt(k^2 + alpha^2 W11 / W3); with
// the preview term the loop settles at the static optimum of x'W1x + u'W3u subject to
// A x + B u + f = 0, x1 = m f2 k / k_lqr^2. So
//   factor = k / k_lqr = (1 + (alpha / k)^2 W11 / W3)^(-1/2),
// independent of m, c and W22. The paper's printed values agree with it to 7 digits.
#pragma once

#include <vector>

namespace vibiso {

struct Table1Entry {
  double w3, w11, w22;  // the weights (paper units)
  double factor;        // computed: DesignLqPreview + DcGainReduction on model 1
  double paper;         // the printed value (7 significant digits)
};

// The paper's model 1 constants (ft, lbf, slug, A).
inline constexpr double kTable1MassSlug = 100.0 / (9.80665 / 0.3048);  // 100 lbm
inline constexpr double kTable1Stiffness = 0.3;                        // lbf/ft
inline constexpr double kTable1Damping = 0.000622;                     // lbf s/ft
inline constexpr double kTable1Alpha = 5.0;                            // lbf/A

// The 125 entries, ordered W3 (outer), W11, W22 (inner), each over 0.01, 0.1, 1, 10, 100.
// NumericalError if a design fails (it does not for these weights).
std::vector<Table1Entry> ReproduceTable1();

// The printed Table I value for (w3, w11) (it does not depend on W22); NaN for weights that are
// not in the table.
double Table1PrintedValue(double w3, double w11);

// The closed form above, for stiffness k > 0, actuator gain alpha, W11 >= 0, W3 > 0.
double DcGainReductionClosedForm(double stiffness, double alpha, double w11, double w3);

}  // namespace vibiso
