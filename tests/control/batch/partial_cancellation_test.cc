// Reference optima: tests/control/batch/reference/qp_reference.json, an exact active-set
// enumeration in numpy (independent of NLopt). Regenerate with
//   /usr/bin/python3 tests/control/batch/reference/qp_reference.py
#include "vibiso/control/batch/partial_cancellation.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

using testing::RandomUniform;

// KKT residual of the QP answer (see partial_cancellation.h): SLSQP to 1e-12 then an exact
// active-set solve leave rounding only; 1e-8 is the acceptance bar of the design.
constexpr double kKktTol = 1e-8;
// Actuator limit: the polish makes C alpha <= u_max hold in floating point, checked with the
// same product the test evaluates, so exactly.
constexpr double kLimitTol = 0.0;
// Objective vs the exact reference, relative to J(1) = ||D 1||^2: both are solutions of the same
// small linear KKT system, agreeing to rounding (cond of these systems < 1e4).
constexpr double kRefObjectiveTol = 1e-10;
// D beta vs the reference, relative to ||D 1||: J - J* >= ||D (beta - beta*)||^2 for a feasible
// beta, so D beta is certain to sqrt of the objective tolerance.
constexpr double kRefResidualTol = 1e-5;
// A point with a wrong active set has an O(1) residual; anything above this is "detected".
constexpr double kDetectTol = 1e-2;

// A random instance whose limits bind: u_max a fraction of the full-cancellation command, one
// value for all actuators (the paper's case) when `common`.
PartialCancellationProblem RandomProblem(Eigen::Index f, Eigen::Index m, Eigen::Index q,
                                         bool common, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> frac(0.15, 0.85);
  PartialCancellationProblem p;
  p.D = RandomUniform(q, f, *rng);
  p.C = RandomUniform(m, f, *rng);
  const Eigen::VectorXd need = p.C.rowwise().sum();
  if (common) {
    p.u_max = Eigen::VectorXd::Constant(m, frac(*rng) * need.maxCoeff());
  } else {
    p.u_max.resize(m);
    for (Eigen::Index k = 0; k < m; ++k) p.u_max(k) = frac(*rng) * need(k);
  }
  return p;
}

void ExpectWithinLimits(const PartialCancellationProblem& p, const CancellationAllocation& a) {
  const Eigen::VectorXd cmd = p.C * a.alpha;
  for (Eigen::Index k = 0; k < cmd.size(); ++k) {
    EXPECT_LE(cmd(k), p.u_max(k) * (1.0 + kLimitTol)) << "actuator " << k;
    EXPECT_LE(a.worst_case_command(k), p.u_max(k) * (1.0 + kLimitTol)) << "actuator " << k;
  }
  EXPECT_GE(a.alpha.minCoeff(), 0.0);
  EXPECT_LE(a.alpha.maxCoeff(), 1.0);
  EXPECT_TRUE(testing::MatrixNear(
      a.beta, Eigen::VectorXd(Eigen::VectorXd::Ones(a.alpha.size()) - a.alpha), 0.0));
  EXPECT_NEAR(a.objective, (p.D * a.beta).squaredNorm(), 1e-12 * (1.0 + a.objective));
}

// D = I (2 outputs), one actuator that can afford one frequency: yes/no cancels one (J = 1), the
// QP splits the authority, beta = (1/2, 1/2), J = 1/2.
PartialCancellationProblem SplitProblem() {
  PartialCancellationProblem p;
  p.D = Eigen::MatrixXd::Identity(2, 2);
  p.C = Eigen::MatrixXd::Ones(1, 2);
  p.u_max = Eigen::VectorXd::Ones(1);
  return p;
}

TEST(AllocateByQp, KktResidualIsSmallOnRandomInstances) {
  std::mt19937_64 rng(2004);
  struct Shape {
    int f, m, q;
  };
  const std::vector<Shape> shapes = {{5, 6, 6}, {3, 2, 4}, {8, 6, 6},  {12, 4, 3},
                                     {1, 1, 1}, {6, 6, 2}, {20, 6, 6}, {4, 1, 5}};
  int count = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 64; ++trial) {
    const Shape s = shapes[trial % shapes.size()];
    const PartialCancellationProblem p = RandomProblem(s.f, s.m, s.q, trial % 2 == 0, &rng);
    const CancellationAllocation a = AllocateByQp(p);
    ASSERT_EQ(a.solver, "slsqp") << "trial " << trial;
    EXPECT_LT(a.kkt_residual, kKktTol) << "trial " << trial << " f=" << s.f << " m=" << s.m
                                       << " q=" << s.q << " nlopt " << a.nlopt_status;
    EXPECT_LT(KktResidual(p, a.beta), kKktTol) << "trial " << trial;
    ExpectWithinLimits(p, a);
    worst = std::max(worst, a.kkt_residual);
    ++count;
  }
  EXPECT_GE(count, 50);
  RecordProperty("worst_kkt_residual", ShortNumber(worst));
}

TEST(AllocateByQp, NeverWorseThanYesNo) {
  std::mt19937_64 rng(2005);
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Index f = 1 + trial % 9;
    const PartialCancellationProblem p =
        RandomProblem(f, 1 + trial % 5, 1 + trial % 7, trial % 3 == 0, &rng);
    const CancellationAllocation qp = AllocateByQp(p);
    const CancellationAllocation yn = AllocateYesNo(p);
    EXPECT_LE(qp.objective, yn.objective) << "trial " << trial;
    ExpectWithinLimits(p, yn);
  }
}

TEST(AllocateByQp, RoughSolvesStillKeepEveryActuatorWithinItsLimit) {
  // A loose tolerance and a handful of evaluations leave SLSQP's point off the constraints; the
  // polish must still return a point inside every limit and no worse than yes/no.
  std::mt19937_64 rng(2009);
  QpOptions rough;
  rough.tolerance = 1e-2;
  for (int trial = 0; trial < 30; ++trial) {
    rough.max_evaluations = 1 + trial % 4;
    const PartialCancellationProblem p = RandomProblem(6, 6, 6, trial % 2 == 0, &rng);
    const CancellationAllocation a = AllocateByQp(p, rough);
    ExpectWithinLimits(p, a);
    EXPECT_LE(a.objective, AllocateYesNo(p).objective) << "trial " << trial;
    EXPECT_LE(a.evaluations, rough.max_evaluations);
  }
}

TEST(AllocateByQp, PartialCancellationBeatsYesNoWhenTheLimitBinds) {
  const PartialCancellationProblem p = SplitProblem();
  const CancellationAllocation yn = AllocateYesNo(p);
  EXPECT_EQ(yn.solver, "yesno-exhaustive");
  EXPECT_DOUBLE_EQ(yn.objective, 1.0);
  const CancellationAllocation qp = AllocateByQp(p);
  EXPECT_LT(qp.objective, yn.objective - 0.4);
  EXPECT_NEAR(qp.objective, 0.5, 1e-12);
  EXPECT_TRUE(testing::MatrixNear(qp.alpha, Eigen::Vector2d(0.5, 0.5), 1e-9));
  EXPECT_FALSE(qp.full);
  EXPECT_GT(qp.evaluations, 0);
  ExpectWithinLimits(p, qp);
}

TEST(AllocateByQp, LargeLimitCancelsEverythingWithoutASolve) {
  std::mt19937_64 rng(2006);
  PartialCancellationProblem p = RandomProblem(5, 6, 6, true, &rng);
  p.u_max = Eigen::VectorXd::Constant(6, 1e3);
  for (const CancellationAllocation& a : {AllocateByQp(p), AllocateYesNo(p)}) {
    EXPECT_EQ(a.solver, "full");
    EXPECT_TRUE(a.full);
    EXPECT_TRUE(testing::MatrixNear(a.alpha, Eigen::VectorXd::Ones(5), 0.0));
    EXPECT_EQ(a.objective, 0.0);
    EXPECT_EQ(a.evaluations, 0);
  }
  EXPECT_EQ(AllocateByQp(p).kkt_residual, 0.0);
  // Exactly at the limit still counts as fitting.
  p.u_max = p.C * Eigen::VectorXd::Ones(5);
  EXPECT_EQ(AllocateByQp(p).solver, "full");
}

TEST(KktResidual, DetectsNonOptimalPoints) {
  const PartialCancellationProblem p = SplitProblem();
  EXPECT_GT(KktResidual(p, Eigen::Vector2d(1.0, 1.0)), kDetectTol);  // no cancellation
  EXPECT_GT(KktResidual(p, Eigen::Vector2d(0.0, 1.0)), kDetectTol);  // the yes/no point
  EXPECT_GT(KktResidual(p, Eigen::Vector2d(0.3, 0.7)), kDetectTol);  // feasible, on the edge
  EXPECT_LT(KktResidual(p, Eigen::Vector2d(0.5, 0.5)), 1e-14);       // the optimum
  // Infeasible (too much cancellation) shows as a primal violation of about its size.
  EXPECT_NEAR(KktResidual(p, Eigen::Vector2d(0.0, 0.0)), 1.0 / std::sqrt(2.0), 1e-12);
  std::mt19937_64 rng(2007);
  for (int trial = 0; trial < 10; ++trial) {
    const PartialCancellationProblem r = RandomProblem(5, 6, 6, true, &rng);
    EXPECT_GT(KktResidual(r, Eigen::VectorXd::Ones(5)), kDetectTol) << "trial " << trial;
  }
}

TEST(AllocateByQp, MatchesExactActiveSetReference) {
  const std::string path = std::string(VIBISO_CONTROL_REFERENCE_DIR) + "/qp_reference.json";
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot read " << path;
  const nlohmann::json ref = nlohmann::json::parse(in);
  auto matrix = [](const nlohmann::json& j) {
    const auto rows = static_cast<Eigen::Index>(j.size());
    const auto cols = static_cast<Eigen::Index>(j.at(0).size());
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) {
      for (Eigen::Index k = 0; k < cols; ++k) m(i, k) = j.at(i).at(k).get<double>();
    }
    return m;
  };
  auto vector = [](const nlohmann::json& j) {
    Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
    for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = j.at(i).get<double>();
    return v;
  };
  const auto& instances = ref.at("instances");
  ASSERT_GE(instances.size(), 20u);
  double worst_gap = 0.0;
  for (size_t n = 0; n < instances.size(); ++n) {
    const auto& inst = instances[n];
    PartialCancellationProblem p;
    p.D = matrix(inst.at("D"));
    p.C = matrix(inst.at("C"));
    p.u_max = vector(inst.at("u_max"));
    const double j_ref = inst.at("objective").get<double>();
    const Eigen::VectorXd d_beta_ref = vector(inst.at("D_beta"));
    const double j1 = p.D.rowwise().sum().squaredNorm();
    const CancellationAllocation a = AllocateByQp(p);
    const double gap = std::abs(a.objective - j_ref) / j1;
    worst_gap = std::max(worst_gap, gap);
    EXPECT_LT(gap, kRefObjectiveTol) << "instance " << n << ": " << a.objective << " vs " << j_ref;
    EXPECT_LT((a.worst_case_residual - d_beta_ref).norm(), kRefResidualTol * std::sqrt(j1))
        << "instance " << n;
    ExpectWithinLimits(p, a);
  }
  RecordProperty("worst_objective_gap", ShortNumber(worst_gap));
}

TEST(AllocateYesNo, ExhaustiveIsOptimalAmongSubsets) {
  // f = 3, one actuator: frequency costs 0.6, 0.5, 0.5 against a limit of 1; amplitudes 0.9,
  // 0.6, 0.6. Greedy by amplitude would take {0} only; the best subset is {1, 2}.
  PartialCancellationProblem p;
  p.D = Eigen::RowVector3d(0.9, 0.6, 0.6);
  p.C = Eigen::RowVector3d(0.6, 0.5, 0.5);
  p.u_max = Eigen::VectorXd::Ones(1);
  const CancellationAllocation a = AllocateYesNo(p);
  EXPECT_EQ(a.solver, "yesno-exhaustive");
  // Worst case adds amplitudes: {0}: (0.6 + 0.6)^2 = 1.44; {1, 2}: 0.9^2 = 0.81.
  EXPECT_TRUE(testing::MatrixNear(a.alpha, Eigen::Vector3d(0.0, 1.0, 1.0), 0.0));
  EXPECT_NEAR(a.objective, 0.81, 1e-15);
  EXPECT_EQ(a.kkt_residual, 0.0);
}

TEST(AllocateYesNo, GreedyAboveSixteenFrequenciesIsFeasible) {
  std::mt19937_64 rng(2008);
  const PartialCancellationProblem p = RandomProblem(20, 6, 6, true, &rng);
  const CancellationAllocation a = AllocateYesNo(p);
  EXPECT_EQ(a.solver, "yesno-greedy");
  ExpectWithinLimits(p, a);
  for (Eigen::Index i = 0; i < a.alpha.size(); ++i) {
    EXPECT_TRUE(a.alpha(i) == 0.0 || a.alpha(i) == 1.0);
  }
  // Nothing skipped would still fit: greedy stops only at frequencies that do not.
  for (Eigen::Index i = 0; i < a.alpha.size(); ++i) {
    if (a.alpha(i) == 1.0) continue;
    Eigen::VectorXd more = a.alpha;
    more(i) = 1.0;
    EXPECT_FALSE(((p.C * more).array() <= p.u_max.array()).all()) << "frequency " << i;
  }
  EXPECT_LE(AllocateByQp(p).objective, a.objective);
}

std::string ErrorOf(const PartialCancellationProblem& p) {
  try {
    AllocateByQp(p);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage) << e.what();
    return e.what();
  }
  return "no throw";
}

TEST(AllocateByQp, BadInputIsUsageErrorNamingTheArgument) {
  PartialCancellationProblem p = SplitProblem();
  p.D(1, 0) = -0.1;
  EXPECT_NE(ErrorOf(p).find("D(1,0)"), std::string::npos) << ErrorOf(p);
  p = SplitProblem();
  p.C(0, 1) = -1.0;
  EXPECT_NE(ErrorOf(p).find("C(0,1)"), std::string::npos) << ErrorOf(p);
  p = SplitProblem();
  p.C = Eigen::MatrixXd::Ones(1, 3);
  EXPECT_NE(ErrorOf(p).find("C is 1x3"), std::string::npos) << ErrorOf(p);
  p = SplitProblem();
  p.u_max = Eigen::VectorXd::Ones(2);
  EXPECT_NE(ErrorOf(p).find("u_max has 2"), std::string::npos) << ErrorOf(p);
  p = SplitProblem();
  p.u_max(0) = 0.0;
  EXPECT_NE(ErrorOf(p).find("u_max(0)"), std::string::npos) << ErrorOf(p);
  p = SplitProblem();
  p.D = Eigen::MatrixXd(0, 2);
  EXPECT_NE(ErrorOf(p).find("D is 0x2"), std::string::npos) << ErrorOf(p);
  p = SplitProblem();
  QpOptions o;
  o.tolerance = 0.0;
  EXPECT_THROW(AllocateByQp(p, o), Error);
  EXPECT_THROW(KktResidual(p, Eigen::VectorXd::Ones(3)), Error);
}

}  // namespace
}  // namespace vibiso
