// The C export (files/export/controller_c.h): for each supported method the generated code
// compiles with the system C compiler (-std=c99 -Wall -Wextra -Werror -pedantic) and, fed the
// record of a short closed loop run with the library controller, reproduces the library's
// commands sample by sample; a perturbed coefficient breaks the agreement. Also the JSON export
// (controller_json.h) and the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "files/export/generated_c_runner.h"
#include "test_util.h"
#include "vibiso/control/feedforward_design.h"
#include "vibiso/core/error.h"
#include "vibiso/dsp/fir.h"
#include "vibiso/files/export/controller_c.h"
#include "vibiso/files/export/controller_json.h"

namespace vibiso {
namespace {

using testing::Disagreement;
using testing::ExpectErrorNaming;
using testing::RunGenerated;

// Double: the generated code does the library's arithmetic in the library's order except for
// the summation order inside the matrix products (Eigen vectorises) and, for fdcb, an FFT or QR
// replaced by the same sums; rounding differences of ~1e-16 relative grow through the RLS or
// LMS recursion to well below 1e-9 of the command's scale over a few thousand samples.
constexpr double kExportDoubleAgreement = 1e-9;
// Float: 24-bit arithmetic (eps 6e-8) through the same recursions over 2000 samples: measured
// 1e-7 .. 4e-6 here (the RLS methods lose most, through H P H^T); 1e-4 leaves a margin of 25.
constexpr double kExportFloatAgreement = 1e-4;
// A coefficient perturbed by 1e-3 relative must move the commands by far more than the
// double agreement.
constexpr double kExportPerturbedAtLeast = 1e-6;
// The closed loops clip the commands at these limits (actuator units, a little below each
// loop's largest command), so that some u_applied(k) differ from u(k) and the generated code
// must use the applied ones as the library does.
constexpr double kExportClipLimit = 1.0;
constexpr double kExportBasisClipLimit = 0.8;
constexpr double kExportLmsClipLimit = 0.4;

Eigen::MatrixXd Normal(Eigen::Index r, Eigen::Index c, std::uint64_t seed, double scale) {
  std::mt19937_64 g(seed);
  return scale * testing::RandomNormal(r, c, g);
}

FeedforwardDesign Base(Eigen::Index q, Eigen::Index m) {
  FeedforwardDesign d;
  d.fs = 1000.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    d.actuator_names.push_back("u" + std::to_string(i + 1));
    d.actuator_units.push_back("V");
  }
  for (Eigen::Index i = 0; i < q; ++i) {
    d.sensor_names.push_back("y" + std::to_string(i + 1));
    d.sensor_units.push_back("m/s^2");
  }
  d.model_method = "clearbox";
  return d;
}

// A stable ARX of order 2: q = 2 sensors, m = 2 actuators.
ArxModel SmallArx() {
  ArxModel a;
  a.dt = 1e-3;
  a.alpha = {0.5 * Eigen::MatrixXd::Identity(2, 2) + Normal(2, 2, 1, 0.05),
             -0.2 * Eigen::MatrixXd::Identity(2, 2) + Normal(2, 2, 2, 0.05)};
  a.beta = {Eigen::MatrixXd::Identity(2, 2) + Normal(2, 2, 3, 0.2), Normal(2, 2, 4, 0.3)};
  return a;
}

FirModel SmallFir(Eigen::Index q, Eigen::Index m, int taps, std::uint64_t seed) {
  FirModel f;
  f.dt = 1e-3;
  for (int j = 0; j < taps; ++j) f.taps.push_back(Normal(q, m, seed + j, 1.0 / (1.0 + j)));
  return f;
}

// Tones at the given frequencies on each of q channels, plus a little white noise.
Eigen::MatrixXd Tones(Eigen::Index n, Eigen::Index q, const std::vector<double>& hz, double fs,
                      std::uint64_t seed) {
  Eigen::MatrixXd d = Normal(n, q, seed, 0.01);
  for (Eigen::Index c = 0; c < q; ++c) {
    for (std::size_t i = 0; i < hz.size(); ++i) {
      const double a = 0.5 + 0.3 * static_cast<double>(c + i),
                   ph = 0.7 * static_cast<double>(c + 2 * i);
      for (Eigen::Index k = 0; k < n; ++k) {
        d(k, c) += a * std::cos(2.0 * M_PI * hz[i] / fs * static_cast<double>(k) + ph);
      }
    }
  }
  return d;
}

// The closed loop with the library controller: y(k) from the plant (an ARX driven by the
// applied u(k-1), ... or an FIR with G_0 = 0) plus the disturbance; u_applied = u clipped at
// +-limit (so the record also exercises u_applied != u).
testing::ControllerRecord ClosedLoop(const FeedforwardDesign& design, const Eigen::MatrixXd& x,
                                     const Eigen::MatrixXd& disturbance, const ArxModel* arx,
                                     const FirModel* fir, double limit) {
  auto c = MakeController(design);
  const Eigen::Index n = disturbance.rows(), q = c->sensors(), m = c->actuators();
  testing::ControllerRecord r;
  r.x = x;
  r.y = Eigen::MatrixXd::Zero(n, q);
  r.u = Eigen::MatrixXd::Zero(n, m);
  r.u_applied = Eigen::MatrixXd::Zero(n, m);
  Eigen::VectorXd u(m), xk(std::max<Eigen::Index>(x.cols(), 0));
  for (Eigen::Index k = 0; k < n; ++k) {
    if (x.cols() > 0) xk = x.row(k).transpose();
    c->Command(xk, u);
    r.u.row(k) = u.transpose();
    r.u_applied.row(k) = u.cwiseMax(-limit).cwiseMin(limit).transpose();
    Eigen::VectorXd y = disturbance.row(k).transpose();
    if (arx != nullptr) {
      for (int i = 0; i < arx->order(); ++i) {
        if (k - 1 - i < 0) break;
        y += arx->alpha[i] * r.y.row(k - 1 - i).transpose() +
             arx->beta[i] * r.u_applied.row(k - 1 - i).transpose();
      }
    } else {
      for (Eigen::Index j = 1; j < fir->length(); ++j) {
        if (k - j < 0) break;
        y += fir->taps[j] * r.u_applied.row(k - j).transpose();
      }
    }
    r.y.row(k) = y.transpose();
    c->Observe(y, r.u_applied.row(k).transpose());
  }
  return r;
}

// The generated source with the first entry of array `name` scaled by 1 + 1e-3.
std::string Perturbed(const std::string& source, const std::string& name) {
  const std::size_t at = source.find(" " + name + "[");
  EXPECT_NE(at, std::string::npos) << name;
  if (at == std::string::npos) return source;
  const std::size_t open = source.find('{', at);
  std::size_t begin = source.find_first_not_of(" \n", open + 1);
  std::size_t end = source.find_first_of(",\n}", begin);
  std::string literal = source.substr(begin, end - begin);
  const bool is_float = !literal.empty() && literal.back() == 'f';
  if (is_float) literal.pop_back();
  double v = std::stod(literal);
  if (v == 0.0) v = 1e-3;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v * (1.0 + 1e-3));
  std::string replacement =
      std::string(buf) + (std::string(buf).find_first_of(".e") == std::string::npos ? ".0" : "") +
      (is_float ? "f" : "");
  return source.substr(0, begin) + replacement + source.substr(end);
}

struct Case {
  FeedforwardDesign design;
  testing::ControllerRecord record;
  std::string coefficient;  // an array of the generated code to perturb
  bool cancels = true;      // the loop reduces the error (the adaptive methods)
};

Case SineCosineCase() {
  Case c;
  c.design = Base(2, 2);
  SineCosineDesign& m = c.design.method_design.emplace<SineCosineDesign>();
  m.disturbance_free = SmallArx();
  m.options.frequencies_hz = {50.0, 120.0};
  m.options.track = false;
  m.options.rls.regularization = 1e-5;  // the ridge path too
  const ArxModel arx = m.disturbance_free;
  const Eigen::MatrixXd d = Tones(2000, 2, {50.0, 120.0}, 1000.0, 7);
  c.record = ClosedLoop(c.design, Eigen::MatrixXd(2000, 0), d, &arx, nullptr, kExportClipLimit);
  c.coefficient = "BETA";
  return c;
}

Case AdaptiveBasisCase() {
  Case c;
  c.design = Base(2, 2);
  AdaptiveBasisDesign& m = c.design.method_design.emplace<AdaptiveBasisDesign>();
  m.disturbance_free = SmallArx();
  m.options.frequencies = 1;  // N = 3, delays 1 2 4
  const ArxModel arx = m.disturbance_free;
  const Eigen::MatrixXd d = Tones(2000, 2, {80.0}, 1000.0, 8);
  c.record =
      ClosedLoop(c.design, Eigen::MatrixXd(2000, 0), d, &arx, nullptr, kExportBasisClipLimit);
  c.coefficient = "ALPHA";
  return c;
}

// weighted: the error weighting's band-pass (30 - 120 Hz around the 60 Hz tone, two sections)
// on the errors and the references.
Case MeLmsCase(bool normalized, bool weighted = false) {
  Case c;
  c.design = Base(2, 2);
  MeLmsDesign& m = c.design.method_design.emplace<MeLmsDesign>();
  m.plant_fir = SmallFir(2, 2, 6, 20);
  m.plant_fir.taps[0].setZero();  // no feedthrough: y(k) needs u only up to k - 1
  m.options.taps = 8;
  m.options.normalized = normalized;
  if (weighted) {
    m.options.error_band_low_hz = 30.0;
    m.options.error_band_high_hz = 120.0;
    m.options.error_band_sections = 2;
  }
  m.options.leakage = normalized ? 0.0 : 1e-3;
  m.mu = normalized ? 0.1 : 2e-3;
  m.reference_names = {"x1"};
  m.reference_units = {"N"};
  const FirModel plant = m.plant_fir;
  const Eigen::MatrixXd x = Tones(2000, 1, {60.0}, 1000.0, 9);
  Eigen::MatrixXd d = 0.8 * x * Eigen::RowVector2d(1.0, -0.6);
  for (Eigen::Index k = 3; k < d.rows(); ++k)
    d.row(k) += 0.3 * x.row(k - 3) * Eigen::RowVector2d(0.2, 1.0);
  c.record = ClosedLoop(c.design, x, d, nullptr, &plant, kExportLmsClipLimit);
  c.coefficient = "MODEL";
  return c;
}

Case FdcbCase(bool synchronous) {
  Case c;
  c.design = Base(2, 2);
  FrequencyDomainClearBoxDesign& m =
      c.design.method_design.emplace<FrequencyDomainClearBoxDesign>();
  const FirModel plant = SmallFir(2, 2, 5, 30);
  FirModel causal = plant;
  causal.taps[0].setZero();
  // One tone on the synchronous path (the generated arrays of one entry), two on the other.
  m.options.frequencies_hz =
      synchronous ? std::vector<double>{50.0} : std::vector<double>{52.3, 131.7};
  m.options.batch = synchronous ? 40 : 60;
  m.options.settle = 10;
  m.options.learning.gain = 0.6;
  m.options.learning.law = LearningLaw::kSvd;
  for (double f : m.options.frequencies_hz)
    m.plant_response.push_back(FirFrequencyResponse(causal, f));
  const Eigen::MatrixXd d = Tones(2000, 2, m.options.frequencies_hz, 1000.0, 10);
  c.record = ClosedLoop(c.design, Eigen::MatrixXd(2000, 0), d, nullptr, &causal, kExportClipLimit);
  c.coefficient = "L_RE";
  return c;
}

Case AdjointCase() {
  Case c;
  c.design = Base(2, 2);
  AdjointRcDesign& m = c.design.method_design.emplace<AdjointRcDesign>();
  m.plant_fir = SmallFir(2, 2, 4, 50);
  m.plant_fir.taps[0].setZero();
  m.options.period = 20;  // 50 Hz at 1 kHz
  m.options.gain = 0.05;
  const FirModel plant = m.plant_fir;
  const Eigen::MatrixXd d = Tones(2000, 2, {50.0, 100.0}, 1000.0, 11);
  c.record = ClosedLoop(c.design, Eigen::MatrixXd(2000, 0), d, nullptr, &plant, kExportClipLimit);
  c.coefficient = "BW";
  return c;
}

// lqff: a made-up 3-state design with two derivatives of the reference, run against its own
// model (s(k+1) = Ad s + Bd u_applied + Ed w, y = Cy s + Dy u_applied + Fy w + noise); with
// current_state the actuator current is a state set from u_applied, else the design input is
// recovered from u_applied through current_row / current_input.
Case LqffCase(bool current_state) {
  Case c;
  c.design = Base(2, 1);
  c.design.fs = 100.0;
  LqffDesign& m = c.design.method_design.emplace<LqffDesign>();
  m.model = "made-up";
  m.state_names = {"position", "velocity", "current"};
  m.state_units = {"m", "m/s", "A"};
  m.input_unit = "A";
  m.disturbance_unit = "m/s^2";
  LqffControllerData& k = m.controller;
  k.dt = 0.01;
  k.Ad = 0.6 * Eigen::MatrixXd::Identity(3, 3) + Normal(3, 3, 60, 0.05);
  k.Bd = Normal(3, 1, 61, 0.5);
  k.Ed = Normal(3, 1, 62, 0.5);
  k.K = Normal(1, 3, 63, 0.3);
  k.g = Eigen::Vector3d(0.5, 0.02, 1e-3);
  k.L = Normal(3, 2, 64, 0.2);
  k.Cy = Normal(2, 3, 65, 1.0);
  k.Dy = Normal(2, 1, 66, 0.1);
  k.Fy = Normal(2, 1, 67, 0.1);
  k.current_row = Normal(1, 3, 68, 0.2);
  k.current_input = 0.8;
  k.current_state = current_state ? 2 : -1;
  const Eigen::Index n = 1500;
  const Eigen::MatrixXd w = Tones(n, 1, {2.0, 7.0}, 100.0, 69);
  const Eigen::MatrixXd noise = Normal(n, 2, 70, 0.01);
  auto lib = MakeController(c.design);
  testing::ControllerRecord& r = c.record;
  r.x = w;
  r.y = Eigen::MatrixXd::Zero(n, 2);
  r.u = Eigen::MatrixXd::Zero(n, 1);
  r.u_applied = Eigen::MatrixXd::Zero(n, 1);
  Eigen::VectorXd state = Eigen::VectorXd::Zero(3), u(1);
  for (Eigen::Index t = 0; t < n; ++t) {
    lib->Command(w.row(t).transpose(), u);
    r.u(t, 0) = u(0);
    r.u_applied(t, 0) = std::clamp(u(0), -kExportLmsClipLimit, kExportLmsClipLimit);
    const Eigen::VectorXd y =
        k.Cy * state + k.Dy * r.u_applied(t, 0) + k.Fy * w(t, 0) + noise.row(t).transpose();
    r.y.row(t) = y.transpose();
    lib->Observe(y, r.u_applied.row(t).transpose());
    state = k.Ad * state + k.Bd * r.u_applied(t, 0) + k.Ed * w(t, 0);
  }
  c.coefficient = "AD";
  c.cancels = false;
  return c;
}

void ExpectReproduces(const Case& c, const std::string& prefix) {
  CExportOptions o;
  o.name = prefix;
  o.header_name = prefix + ".h";
  const GeneratedC g = GenerateControllerC(c.design, o);
  // Non-trivial: the commands move, some are clipped, and the loop reduced the error.
  ASSERT_GT(c.record.u.cwiseAbs().maxCoeff(), 0.1);
  EXPECT_GT((c.record.u - c.record.u_applied).cwiseAbs().maxCoeff(), 0.0)
      << "no command was clipped: the record does not exercise u_applied != u";
  const Eigen::Index n = c.record.y.rows();
  if (c.cancels) {
    EXPECT_LT(c.record.y.bottomRows(200).squaredNorm(), c.record.y.topRows(200).squaredNorm())
        << "the closed loop did not reduce the error";
  }
  const Eigen::MatrixXd u = RunGenerated(g, prefix, c.record);
  const double agreement = Disagreement(u, c.record.u);
  EXPECT_LT(agreement, kExportDoubleAgreement) << "double, " << n << " samples";
  std::printf("[ %s ] max |u| %.3g, clipped samples %lld\n", prefix.c_str(),
              c.record.u.cwiseAbs().maxCoeff(),
              static_cast<long long>(((c.record.u - c.record.u_applied).array() != 0.0).count()));
  std::printf("[ %s ] double: max |u_c - u_lib| / max |u_lib| = %.3g over %lld samples\n",
              prefix.c_str(), agreement, static_cast<long long>(n));

  GeneratedC bad = g;
  bad.source = Perturbed(g.source, c.coefficient);
  EXPECT_GT(Disagreement(RunGenerated(bad, prefix, c.record), c.record.u), kExportPerturbedAtLeast)
      << "perturbing " << c.coefficient << " did not change the commands";

  o.precision = CPrecision::kFloat;
  const GeneratedC gf = GenerateControllerC(c.design, o);
  const double float_agreement = Disagreement(RunGenerated(gf, prefix, c.record), c.record.u);
  EXPECT_LT(float_agreement, kExportFloatAgreement) << "float";
  std::printf("[ %s ] float: %.3g\n", prefix.c_str(), float_agreement);
}

TEST(ControllerC, SineCosineReproducesTheLibrary) { ExpectReproduces(SineCosineCase(), "sc"); }
TEST(ControllerC, AdaptiveBasisReproducesTheLibrary) {
  ExpectReproduces(AdaptiveBasisCase(), "ab");
}
TEST(ControllerC, MeLmsReproducesTheLibrary) { ExpectReproduces(MeLmsCase(false), "lms"); }
TEST(ControllerC, NormalizedMeLmsReproducesTheLibrary) {
  ExpectReproduces(MeLmsCase(true), "nlms");
}
TEST(ControllerC, MeLmsWithErrorWeightingReproducesTheLibrary) {
  ExpectReproduces(MeLmsCase(false, true), "wlms");
}
TEST(ControllerC, NormalizedMeLmsWithErrorWeightingReproducesTheLibrary) {
  ExpectReproduces(MeLmsCase(true, true), "wnlms");
}

// The band-pass is on the generated path: its coefficient moved by 1e-3 relative moves the
// commands, and the weighted design's commands differ from the unweighted one's.
TEST(ControllerC, ErrorWeightingBandPassIsUsed) {
  const Case c = MeLmsCase(false, true);
  CExportOptions o;
  o.name = "wb";
  o.header_name = "wb.h";
  const GeneratedC g = GenerateControllerC(c.design, o);
  const std::string key = "#define BP_A1 (";
  const std::size_t at = g.source.find(key);
  ASSERT_NE(at, std::string::npos);
  const std::size_t begin = at + key.size(), end = g.source.find(')', begin);
  const double a1 = std::stod(g.source.substr(begin, end - begin));
  GeneratedC bad = g;
  char lit[64];
  std::snprintf(lit, sizeof lit, "%.17g", a1 * (1.0 + 1e-3));
  bad.source.replace(begin, end - begin, lit);
  EXPECT_GT(Disagreement(RunGenerated(bad, "wb", c.record), c.record.u), kExportPerturbedAtLeast)
      << "perturbing BP_A1 did not change the commands";
  const Case plain = MeLmsCase(false, false);
  EXPECT_GT(Disagreement(plain.record.u, c.record.u), kExportPerturbedAtLeast)
      << "the weighting did not change the library's commands";
}

TEST(ControllerC, SynchronousFdcbReproducesTheLibrary) { ExpectReproduces(FdcbCase(true), "fd"); }
TEST(ControllerC, NonSynchronousFdcbReproducesTheLibrary) {
  ExpectReproduces(FdcbCase(false), "fdn");
}

TEST(ControllerC, AdjointReproducesTheLibrary) { ExpectReproduces(AdjointCase(), "adj"); }

TEST(ControllerC, LqffReproducesTheLibrary) { ExpectReproduces(LqffCase(false), "lq"); }
TEST(ControllerC, LqffWithACurrentStateReproducesTheLibrary) {
  ExpectReproduces(LqffCase(true), "lqc");
}

TEST(ControllerC, CostFiguresFollowTheSizes) {
  // melms, no leakage, plain: L M J r + M r I + (L + 1) M r I = 4*6 + 2*8 + 3*16.
  Case c = MeLmsCase(false);
  std::get<MeLmsDesign>(c.design.method_design).options.leakage = 0.0;
  const GeneratedC g = GenerateControllerC(c.design, {});
  EXPECT_EQ(g.cost.per_sample.multiply_adds, 4 * 6 + 2 * 8 + 3 * 16);
  EXPECT_EQ(g.cost.per_sample.divisions, 0);
  // State: x_hist 2 max(I, J) r, v_hist 2 I L M r, w M r I doubles, two ints.
  EXPECT_EQ(g.cost.state_bytes, 8 * (2 * 8 + 2 * 8 * 4 + 16) + 2 * 4);
  EXPECT_EQ(g.cost.constant_bytes, 8 * 4 * 6);
  EXPECT_NE(g.header.find(std::to_string(g.cost.per_sample.multiply_adds) + " multiply-adds"),
            std::string::npos);
  {
    CExportOptions o;
    o.precision = CPrecision::kFloat;
    EXPECT_EQ(GenerateControllerC(c.design, o).cost.constant_bytes, 4 * 4 * 6);
  }  // Weighted, 3 sections: 4 products per section on r = 1 reference and L = 2 errors more;
  // state: the band-pass states 2 x 3 (r + L), the F(x) ring 2 J r, F(eps) L, one more int.
  auto& o = std::get<MeLmsDesign>(c.design.method_design).options;
  o.error_band_low_hz = 30.0;
  o.error_band_high_hz = 120.0;
  o.error_band_sections = 3;
  const GeneratedC w = GenerateControllerC(c.design, {});
  EXPECT_EQ(w.cost.per_sample.multiply_adds, 4 * 6 + 2 * 8 + 3 * 16 + 4 * 3 * (1 + 2));
  EXPECT_EQ(w.cost.per_sample.divisions, 0);
  EXPECT_EQ(w.cost.state_bytes,
            8 * (2 * 8 + 2 * 8 * 4 + 16 + 2 * 3 * (1 + 2) + 2 * 6 * 1 + 2) + 3 * 4);
  EXPECT_EQ(w.cost.constant_bytes, 8 * 4 * 6);
}

// The smallest clear box and fdcb, counted by hand from the generated loops.
TEST(ControllerC, CostFiguresOfTheSmallestClearBoxAndFdcb) {
  FeedforwardDesign d = Base(1, 1);
  SineCosineDesign& m = d.method_design.emplace<SineCosineDesign>();
  m.disturbance_free.dt = 1e-3;
  m.disturbance_free.alpha = {Eigen::MatrixXd::Constant(1, 1, 0.5)};
  m.disturbance_free.beta = {Eigen::MatrixXd::Constant(1, 1, 1.0)};
  m.options.frequencies_hz = {50.0};
  m.options.track = false;
  // q = m = p = 1, L = 1: nb = 2, n = 2 parameters. eta 2, H 2, P H^T 4, S 2, e 2, theta 2,
  // P 4, 1 / lambda 4, symmetrise 1, command 2; divisions: the two solves 2 per parameter and
  // 1 / lambda; one square root; cos and sin.
  const ControllerCost sc = GenerateControllerC(d, {}).cost;
  EXPECT_EQ(sc.per_sample.multiply_adds, 25);
  EXPECT_EQ(sc.per_sample.divisions, 5);
  EXPECT_EQ(sc.per_sample.square_roots, 1);
  EXPECT_EQ(sc.per_sample.trig, 2);

  FeedforwardDesign f = Base(1, 1);
  FrequencyDomainClearBoxDesign& b = f.method_design.emplace<FrequencyDomainClearBoxDesign>();
  b.options.frequencies_hz = {50.0};
  b.options.batch = 40;
  b.options.settle = 10;
  b.plant_response = {Eigen::MatrixXcd::Constant(1, 1, std::complex<double>(0.5, 0.2))};
  // Per sample: command 2, rotator 4, the DFT bin's index and angle 2 and the two products 2;
  // one division (the angle), cos and sin. Per repetition: the phasor 2 + 4, L e 4, the phase
  // reference and re-anchoring 2 + 2 products, 2 divisions and 4 cos/sin.
  const ControllerCost fc = GenerateControllerC(f, {}).cost;
  EXPECT_EQ(fc.per_sample.multiply_adds, 10);
  EXPECT_EQ(fc.per_sample.divisions, 1);
  EXPECT_EQ(fc.per_sample.trig, 2);
  EXPECT_EQ(fc.per_repetition.multiply_adds, 14);
  EXPECT_EQ(fc.per_repetition.divisions, 2);
  EXPECT_EQ(fc.per_repetition.trig, 4);
  EXPECT_EQ(fc.repetition_samples, 50);
}

TEST(ControllerC, RefusesWhatItDoesNotImplement) {
  Case sc = SineCosineCase();
  std::get<SineCosineDesign>(sc.design.method_design).options.track = true;
  ExpectErrorNaming([&] { GenerateControllerC(sc.design, {}); }, ErrorKind::kUsage, "sincos.track");
  Case fd = FdcbCase(true);
  auto& o = std::get<FrequencyDomainClearBoxDesign>(fd.design.method_design).options;
  o.allocation = CancellationAllocationRule::kYesNo;
  o.u_max = Eigen::Vector2d(1.0, 1.0);
  ExpectErrorNaming([&] { GenerateControllerC(fd.design, {}); }, ErrorKind::kUsage,
                    "fdcb.allocation", "yesno");
  ExpectErrorNaming([&] { GenerateControllerC(sc.design, {}); }, ErrorKind::kUsage,
                    "--no-tracking");
  Case lms = MeLmsCase(false);
  auto& lo = std::get<MeLmsDesign>(lms.design.method_design).options;
  lo.error_band_low_hz = 20.0;
  lo.error_band_high_hz = 600.0;  // above fs / 2 = 500 Hz: the library's filter refuses it
  ExpectErrorNaming([&] { GenerateControllerC(lms.design, {}); }, ErrorKind::kUsage, "error band");
  Case adj = AdjointCase();
  std::get<AdjointRcDesign>(adj.design.method_design).options.form = AdjointForm::kBatch;
  ExpectErrorNaming([&] { GenerateControllerC(adj.design, {}); }, ErrorKind::kUsage, "adjoint.form",
                    "batch");
  FeedforwardDesign lq = Base(1, 1);
  lq.method_design.emplace<LqffDesign>();  // empty: invalid
  ExpectErrorNaming([&] { GenerateControllerC(lq, {}); }, ErrorKind::kUsage, "lqff controller");
  CExportOptions bad;
  bad.name = "2fast";
  ExpectErrorNaming([&] { GenerateControllerC(lms.design, bad); }, ErrorKind::kUsage, "--name",
                    "2fast");
  EXPECT_FALSE(IsCIdentifier("static"));
  EXPECT_FALSE(IsCIdentifier("a-b"));
  EXPECT_TRUE(IsCIdentifier("rig_ctrl2"));
}

TEST(ControllerJson, HoldsTheCoefficientsUnitsAndProvenance) {
  Case c = MeLmsCase(false);
  c.design.provenance.command_line = "vibiso synthesize ...";
  const nlohmann::json j = ControllerToJson(c.design, {"design.h5", "abc123"});
  EXPECT_EQ(j["method"], "melms");
  EXPECT_EQ(j["sample_rate_hz"], 1000.0);
  EXPECT_EQ(j["schema"]["design_schema"], "vibiso.ff");
  EXPECT_EQ(j["actuators"][1]["name"], "u2");
  EXPECT_EQ(j["sensors"][0]["unit"], "m/s^2");
  EXPECT_EQ(j["references"][0]["unit"], "N");
  EXPECT_EQ(j["provenance"]["source_sha256"], "abc123");
  EXPECT_EQ(j["provenance"]["command_line"], "vibiso synthesize ...");
  const auto& taps = j["design"]["plant_fir"]["taps"];
  ASSERT_EQ(taps.size(), 6u);
  EXPECT_EQ(taps[2]["unit"], "m/s^2/V");
  EXPECT_EQ(taps[2]["data"][1][0].get<double>(),
            std::get<MeLmsDesign>(c.design.method_design).plant_fir.taps[2](1, 0));
  EXPECT_EQ(j["design"]["options"]["taps"], 8);
  EXPECT_EQ(j["design"]["mu"], 2e-3);

  Case f = FdcbCase(false);
  const nlohmann::json jf = ControllerToJson(f.design, {"d.h5", ""});
  const auto& g = std::get<FrequencyDomainClearBoxDesign>(f.design.method_design).plant_response;
  EXPECT_EQ(jf["design"]["plant_response"][1]["imag"][0][1].get<double>(), g[1](0, 1).imag());
  EXPECT_EQ(jf["design"]["plant_response"][1]["frequency_hz"], 131.7);
  EXPECT_EQ(RatioUnit("m", "m"), "");
  EXPECT_EQ(RatioUnit("V", "m/s"), "V/(m/s)");
}

}  // namespace
}  // namespace vibiso
