#include "vibiso/files/export/controller_c.h"

#include <Eigen/QR>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <complex>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "vibiso/control/adaptive/adaptive_basis.h"
#include "vibiso/control/adaptive/band_filter.h"
#include "vibiso/control/adaptive/me_lms.h"
#include "vibiso/control/adaptive/sine_cosine.h"
#include "vibiso/control/batch/adjoint_rc.h"
#include "vibiso/control/batch/frequency_domain_clear_box.h"
#include "vibiso/control/lq/lqff_controller.h"
#include "vibiso/core/error.h"
#include "vibiso/files/export/controller_json.h"

namespace vibiso {
namespace {

constexpr double kExportTwoPi = 6.28318530717958647692;
// The step counters of the generated code saturate here: they are only compared with small
// numbers (the model order, the basis depth), so saturating keeps the library's behaviour for
// any run length without a 64-bit counter.
constexpr int kCExportCounterCeiling = 1 << 30;

const char* const kCExportKeywords[] = {
    "auto",     "break",  "case",   "char",     "const",     "continue", "default",  "do",
    "double",   "else",   "enum",   "extern",   "float",     "for",      "goto",     "if",
    "inline",   "int",    "long",   "register", "restrict",  "return",   "short",    "signed",
    "sizeof",   "static", "struct", "switch",   "typedef",   "union",    "unsigned", "void",
    "volatile", "while",  "_Bool",  "_Complex", "_Imaginary"};

struct CMember {
  std::string type, name;
  long long count;
  long long element_bytes;
  std::string comment;
};

// Collects the generated text: constants, state members and functions, with their byte counts.
class CEmitter {
 public:
  CEmitter(std::string prefix, CPrecision precision)
      : p_(std::move(prefix)), float_(precision == CPrecision::kFloat) {}

  const std::string& prefix() const { return p_; }
  std::string Real() const { return p_ + "_real"; }
  long long RealBytes() const { return float_ ? 4 : 8; }

  // A literal of the generated precision that reads back to v (double: 17 significant digits).
  std::string Lit(double v, const std::string& what) const {
    if (!std::isfinite(v)) {
      throw UsageError("export controller: " + what + " is not finite; the C code cannot hold it");
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, float_ ? "%.9g" : "%.17g", v);
    std::string s = buf;
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    if (float_) s += "f";
    return s;
  }
  // A double literal whatever the precision (phases and time references).
  static std::string DoubleLit(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    std::string s = buf;
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }

  void RealArray(const std::string& name, const std::vector<double>& values,
                 const std::string& comment) {
    consts_ << "/* " << comment << " */\n";
    consts_ << "static const " << Real() << " " << name << "[" << values.size() << "] = {";
    for (std::size_t i = 0; i < values.size(); ++i) {
      consts_ << (i % 4 == 0 ? "\n    " : " ")
              << Lit(values[i], name + "[" + std::to_string(i) + "]")
              << (i + 1 < values.size() ? "," : "");
    }
    consts_ << "\n};\n";
    constant_bytes_ += RealBytes() * static_cast<long long>(values.size());
  }
  void DoubleArray(const std::string& name, const std::vector<double>& values,
                   const std::string& comment) {
    consts_ << "/* " << comment << " */\n";
    consts_ << "static const double " << name << "[" << values.size() << "] = {";
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i])) {
        throw UsageError("export controller: " + name +
                         " is not finite; the C code cannot hold it");
      }
      consts_ << (i % 4 == 0 ? "\n    " : " ") << DoubleLit(values[i])
              << (i + 1 < values.size() ? "," : "");
    }
    consts_ << "\n};\n";
    constant_bytes_ += 8 * static_cast<long long>(values.size());
  }
  void IntArray(const std::string& name, const std::vector<long long>& values,
                const std::string& comment) {
    consts_ << "/* " << comment << " */\n";
    consts_ << "static const int " << name << "[" << values.size() << "] = {";
    for (std::size_t i = 0; i < values.size(); ++i) {
      consts_ << (i % 8 == 0 ? "\n    " : " ") << values[i] << (i + 1 < values.size() ? "," : "");
    }
    consts_ << "\n};\n";
    constant_bytes_ += 4 * static_cast<long long>(values.size());
  }
  void Define(const std::string& name, long long v) {
    defines_ << "#define " << name << " " << v << "\n";
  }
  void DefineDouble(const std::string& name, double v, const std::string& comment) {
    defines_ << "#define " << name << " (" << DoubleLit(v) << ") /* " << comment << " */\n";
  }
  void DefineReal(const std::string& name, double v, const std::string& comment) {
    defines_ << "#define " << name << " (" << Lit(v, name) << ") /* " << comment << " */\n";
  }

  // count 0: a scalar; else an array of count entries (even 1, so s->name[i] stays valid).
  void State(const std::string& type, const std::string& name, long long count,
             const std::string& comment) {
    long long bytes = 4;
    if (type == "real") bytes = RealBytes();
    if (type == "double" || type == "long long") bytes = 8;
    members_.push_back({type == "real" ? Real() : type, name, count, bytes, comment});
  }

  std::ostringstream& body() { return body_; }
  long long constant_bytes() const { return constant_bytes_; }
  long long state_bytes() const {
    long long b = 0;
    for (const CMember& m : members_) b += std::max(m.count, 1LL) * m.element_bytes;
    return b;
  }

  std::string StructText() const {
    std::ostringstream s;
    s << "typedef struct {\n";
    for (const CMember& m : members_) {
      s << "  " << m.type << " " << m.name;
      if (m.count > 0) s << "[" << m.count << "]";  // 0: a scalar
      s << ";  /* " << m.comment << " */\n";
    }
    s << "} " << p_ << "_state;\n";
    return s.str();
  }
  std::string SourceBody() const {
    return defines_.str() + "\n" + consts_.str() + "\n" + body_.str();
  }

 private:
  std::string p_;
  bool float_;
  std::ostringstream defines_, consts_, body_;
  std::vector<CMember> members_;
  long long constant_bytes_ = 0;
};

std::vector<double> CFlatten(const Eigen::MatrixXd& a) {
  return std::vector<double>(a.data(), a.data() + a.size());
}

std::string CUnits(const std::vector<std::string>& names, const std::vector<std::string>& units) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += ", ";
    s += names[i] + " [" + (i < units.size() ? units[i] : std::string()) + "]";
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// The clear box's shared part: disturbance-effect filter (eq. 16), regression (eq. 17), RLS.

void EmitClearBox(CEmitter& e, const ArxModel& model, const RlsOptions& rls, long long nb,
                  const std::string& plant_unit, ControllerCost* cost) {
  const long long p = model.order(), q = model.outputs(), m = model.inputs(), nt = m * nb;
  e.Define("NP", p);
  e.Define("NQ", q);
  e.Define("NM", m);
  e.Define("NB", nb);
  e.Define("NT", nt);
  e.Define("COUNTER_CEILING", kCExportCounterCeiling);
  e.DefineReal("LAMBDA", rls.forgetting, "RLS forgetting factor lambda_f");
  e.DefineReal("AUTO_GAIN", rls.automatic_gain, "automatic initial covariance gain");
  e.DefineReal("RIDGE", rls.regularization, "anti-windup ridge weight, 0 = off");
  Eigen::MatrixXd alpha(q, p * q), beta(q, p * m);
  for (long long i = 0; i < p; ++i) {
    alpha.middleCols(i * q, q) = model.alpha[static_cast<std::size_t>(i)];
    beta.middleCols(i * m, m) = model.beta[static_cast<std::size_t>(i)];
  }
  e.RealArray("ALPHA", CFlatten(alpha),
              "disturbance-free ARX [alpha_bar_1 .. alpha_bar_p], q x p q column-major "
              "(dimensionless: sensor unit per sensor unit)");
  e.RealArray(
      "BETA", CFlatten(beta),
      "disturbance-free ARX [beta_bar_1 .. beta_bar_p], q x p m column-major, " + plant_unit);
  e.State("real", "y_hist", 2 * p * q, "y(k-1) .. y(k-p), doubled ring buffer, sensor units");
  e.State("real", "u_hist", 2 * p * m, "u_applied(k-1) .. u_applied(k-p), actuator units");
  e.State("int", "f_head", 0, "ring position of y_hist / u_hist");
  e.State("int", "f_steps", 0, "samples filtered (saturating)");
  e.State("real", "b_hist", 2 * p * nb, "basis b(k-1) .. b(k-p), doubled ring buffer");
  e.State("int", "b_head", 0, "ring position of b_hist");
  e.State("int", "b_steps", 0, "basis vectors stored (saturating)");
  e.State("real", "eta", q, "disturbance effect eta(k) of eq. (16), sensor units");
  e.State("real", "theta", nt, "vec(Psi), m x nb column-major: the adapted coefficients");
  e.State("real", "P", nt * nt, "RLS covariance, column-major");
  e.State("int", "rls_init", 0, "covariance initialised");
  e.State("real", "delta", 0, "initial covariance in use");
  e.State("int", "next_ridge", 0, "coordinate of the next ridge pseudo-measurement");
  e.State("real", "H", q * nt, "workspace: regressor H(k), q x m nb");
  e.State("real", "z", q, "workspace: -eta(k)");
  e.State("real", "PHt", nt * q, "workspace: P H^T");
  e.State("real", "S", q * q, "workspace: lambda I + H P H^T and its Cholesky factor");
  e.State("real", "Kt", q * nt, "workspace: gain K^T");
  e.State("real", "e", q, "workspace: a-priori error");
  e.State("real", "ph", nt, "workspace: covariance column of the ridge step");

  const std::string R = e.Real();
  std::ostringstream& b = e.body();
  const bool fixed_delta = rls.initial_covariance > 0.0;
  b << "static void rls_initialize(" << e.prefix() << "_state* s, " << R << " delta) {\n"
    << "  int i;\n"
    << "  for (i = 0; i < NT * NT; ++i) s->P[i] = 0;\n"
    << "  for (i = 0; i < NT; ++i) s->P[i + NT * i] = delta;\n"
    << "  s->delta = delta;\n  s->rls_init = 1;\n  s->next_ridge = 0;\n}\n\n";
  b << "/* One RLS update of H theta = z (control/adaptive/rls.h). */\n"
    << "static void rls_update(" << e.prefix() << "_state* s) {\n"
    << "  int i, r, c, k;\n  " << R << " v;\n"
    << "  if (!s->rls_init) {\n"
    << "    " << R << " power = 0;\n"
    << "    for (i = 0; i < NQ * NT; ++i) power += s->H[i] * s->H[i];\n"
    << "    if (!(power > 0)) return;\n"
    << "    rls_initialize(s, AUTO_GAIN * (" << R << ")NQ / power);\n  }\n"
    << "  for (r = 0; r < NQ; ++r) {\n"
    << "    for (i = 0; i < NT; ++i) {\n"
    << "      v = 0;\n"
    << "      for (k = 0; k < NT; ++k) v += s->P[i + NT * k] * s->H[r + NQ * k];\n"
    << "      s->PHt[i + NT * r] = v;\n    }\n  }\n"
    << "  for (c = 0; c < NQ; ++c) {\n"
    << "    for (r = 0; r < NQ; ++r) {\n"
    << "      v = 0;\n"
    << "      for (k = 0; k < NT; ++k) v += s->H[r + NQ * k] * s->PHt[k + NT * c];\n"
    << "      s->S[r + NQ * c] = v;\n    }\n"
    << "    s->S[c + NQ * c] += LAMBDA;\n  }\n"
    << "  /* Cholesky S = L L^T, L in the lower triangle of S. */\n"
    << "  for (c = 0; c < NQ; ++c) {\n"
    << "    v = s->S[c + NQ * c];\n"
    << "    for (k = 0; k < c; ++k) v -= s->S[c + NQ * k] * s->S[c + NQ * k];\n"
    << "    v = (" << R << ")sqrt((double)v);\n"
    << "    s->S[c + NQ * c] = v;\n"
    << "    for (r = c + 1; r < NQ; ++r) {\n"
    << "      " << R << " w = s->S[r + NQ * c];\n"
    << "      for (k = 0; k < c; ++k) w -= s->S[r + NQ * k] * s->S[c + NQ * k];\n"
    << "      s->S[r + NQ * c] = w / v;\n    }\n  }\n"
    << "  /* K^T = S^-1 (P H^T)^T, column by column. */\n"
    << "  for (i = 0; i < NT; ++i) {\n"
    << "    " << R << "* x = s->Kt + NQ * i;\n"
    << "    for (r = 0; r < NQ; ++r) {\n"
    << "      v = s->PHt[i + NT * r];\n"
    << "      for (k = 0; k < r; ++k) v -= s->S[r + NQ * k] * x[k];\n"
    << "      x[r] = v / s->S[r + NQ * r];\n    }\n"
    << "    for (r = NQ - 1; r >= 0; --r) {\n"
    << "      v = x[r];\n"
    << "      for (k = r + 1; k < NQ; ++k) v -= s->S[k + NQ * r] * x[k];\n"
    << "      x[r] = v / s->S[r + NQ * r];\n    }\n  }\n"
    << "  for (r = 0; r < NQ; ++r) {\n"
    << "    v = s->z[r];\n"
    << "    for (k = 0; k < NT; ++k) v -= s->H[r + NQ * k] * s->theta[k];\n"
    << "    s->e[r] = v;\n  }\n"
    << "  for (i = 0; i < NT; ++i) {\n"
    << "    v = 0;\n"
    << "    for (r = 0; r < NQ; ++r) v += s->Kt[r + NQ * i] * s->e[r];\n"
    << "    s->theta[i] += v;\n  }\n"
    << "  for (c = 0; c < NT; ++c) {\n"
    << "    for (i = 0; i < NT; ++i) {\n"
    << "      v = 0;\n"
    << "      for (r = 0; r < NQ; ++r) v += s->PHt[i + NT * r] * s->Kt[r + NQ * c];\n"
    << "      s->P[i + NT * c] -= v;\n    }\n  }\n";
  if (rls.forgetting != 1.0) {
    b << "  {\n    const " << R << " inv = (" << R << ")1 / LAMBDA;\n"
      << "    for (i = 0; i < NT * NT; ++i) s->P[i] *= inv;\n  }\n";
  }
  if (rls.regularization > 0.0) {
    b << "  {\n"
      << "    const " << R << " w = RIDGE * (" << R << ")NT * ((" << R
      << ")1 - LAMBDA) / s->delta;\n"
      << "    if (w > 0) {\n"
      << "      const int j = s->next_ridge;\n"
      << "      " << R << " sc, f;\n"
      << "      s->next_ridge = (s->next_ridge + 1) % NT;\n"
      << "      for (i = 0; i < NT; ++i) s->ph[i] = s->P[i + NT * j];\n"
      << "      sc = 1 + w * s->ph[j];\n"
      << "      f = w * s->theta[j] / sc;\n"
      << "      for (i = 0; i < NT; ++i) s->theta[i] -= s->ph[i] * f;\n"
      << "      f = w / sc;\n"
      << "      for (c = 0; c < NT; ++c) {\n"
      << "        for (i = 0; i < NT; ++i) s->P[i + NT * c] -= f * s->ph[i] * s->ph[c];\n"
      << "      }\n    }\n  }\n";
  }
  b << "  for (c = 0; c < NT; ++c) {\n"
    << "    for (i = c + 1; i < NT; ++i) {\n"
    << "      v = (" << R << ")0.5 * (s->P[i + NT * c] + s->P[c + NT * i]);\n"
    << "      s->P[i + NT * c] = v;\n      s->P[c + NT * i] = v;\n    }\n  }\n}\n\n";

  b << "/* eta(k) (eq. 16); when adapt, one RLS update of H(k) vec(Psi) = -eta(k) (eq. 17); then\n"
    << "   stores b(k), the basis the command of sample k used. */\n"
    << "static void clear_box_observe(" << e.prefix() << "_state* s, const " << R << "* y, const "
    << R << "* u_applied, const " << R << "* basis, int adapt) {\n"
    << "  int r, c, j, l;\n  " << R << " v;\n"
    << "  for (r = 0; r < NQ; ++r) {\n"
    << "    v = y[r];\n"
    << "    for (c = 0; c < NP * NQ; ++c) v -= ALPHA[r + NQ * c] * s->y_hist[s->f_head * NQ + c];\n"
    << "    for (c = 0; c < NP * NM; ++c) v -= BETA[r + NQ * c] * s->u_hist[s->f_head * NM + c];\n"
    << "    s->eta[r] = v;\n  }\n"
    << "  s->f_head = (s->f_head + NP - 1) % NP;\n"
    << "  for (r = 0; r < NQ; ++r) {\n"
    << "    s->y_hist[s->f_head * NQ + r] = y[r];\n"
    << "    s->y_hist[(s->f_head + NP) * NQ + r] = y[r];\n  }\n"
    << "  for (c = 0; c < NM; ++c) {\n"
    << "    s->u_hist[s->f_head * NM + c] = u_applied[c];\n"
    << "    s->u_hist[(s->f_head + NP) * NM + c] = u_applied[c];\n  }\n"
    << "  if (s->f_steps < COUNTER_CEILING) ++s->f_steps;\n"
    << "  if (adapt && s->f_steps > NP && s->b_steps >= NP) {\n"
    << "    /* H(k)(r, l m + c) = sum_j beta_bar_j(r, c) b_l(k - j). */\n"
    << "    for (l = 0; l < NB; ++l) {\n"
    << "      for (c = 0; c < NQ * NM; ++c) {\n"
    << "        v = 0;\n"
    << "        for (j = 0; j < NP; ++j) v += BETA[c + NQ * NM * j] * s->b_hist[(s->b_head + j) * "
       "NB + l];\n"
    << "        s->H[c + NQ * NM * l] = v;\n      }\n    }\n"
    << "    for (r = 0; r < NQ; ++r) s->z[r] = -s->eta[r];\n"
    << "    rls_update(s);\n  }\n"
    << "  s->b_head = (s->b_head + NP - 1) % NP;\n"
    << "  for (l = 0; l < NB; ++l) {\n"
    << "    s->b_hist[s->b_head * NB + l] = basis[l];\n"
    << "    s->b_hist[(s->b_head + NP) * NB + l] = basis[l];\n  }\n"
    << "  if (s->b_steps < COUNTER_CEILING) ++s->b_steps;\n}\n\n";

  b << "/* u(k) = Psi b(k). */\n"
    << "static void clear_box_command(const " << e.prefix() << "_state* s, const " << R
    << "* basis, " << R << "* u) {\n"
    << "  int a, l;\n"
    << "  for (a = 0; a < NM; ++a) {\n"
    << "    " << R << " v = 0;\n"
    << "    for (l = 0; l < NB; ++l) v += s->theta[a + NM * l] * basis[l];\n"
    << "    u[a] = v;\n  }\n}\n\n";

  b << "static void clear_box_init(" << e.prefix() << "_state* s) {\n"
    << "  int i;\n"
    << "  for (i = 0; i < 2 * NP * NQ; ++i) s->y_hist[i] = 0;\n"
    << "  for (i = 0; i < 2 * NP * NM; ++i) s->u_hist[i] = 0;\n"
    << "  for (i = 0; i < 2 * NP * NB; ++i) s->b_hist[i] = 0;\n"
    << "  for (i = 0; i < NQ; ++i) s->eta[i] = 0;\n"
    << "  for (i = 0; i < NT; ++i) s->theta[i] = 0;\n"
    << "  for (i = 0; i < NT * NT; ++i) s->P[i] = 0;\n"
    << "  s->f_head = 0;\n  s->f_steps = 0;\n  s->b_head = 0;\n  s->b_steps = 0;\n"
    << "  s->rls_init = 0;\n  s->delta = 0;\n  s->next_ridge = 0;\n";
  if (fixed_delta)
    b << "  rls_initialize(s, " << e.Lit(rls.initial_covariance, "initial_covariance") << ");\n";
  b << "}\n\n";

  // Per sample with adaptation on: the filter, the regressor, the RLS step and the command.
  OperationCount& c = cost->per_sample;
  c.multiply_adds += q * (p * q + p * m);  // eta
  c.multiply_adds += nb * q * m * p;       // H
  c.multiply_adds += nt * nt * q;          // P H^T
  c.multiply_adds += q * q * nt;           // S
  for (long long j = 0; j < q; ++j) {      // Cholesky
    c.multiply_adds += j + (q - 1 - j) * j;
    c.divisions += q - 1 - j;
  }
  c.square_roots += q;
  c.multiply_adds += nt * q * (q - 1);  // the two triangular solves per column
  c.divisions += nt * 2 * q;
  c.multiply_adds += q * nt + nt * q + nt * nt * q;  // e, theta, P
  if (rls.forgetting != 1.0) {
    c.multiply_adds += nt * nt;
    c.divisions += 1;
  }
  if (rls.regularization > 0.0) {
    c.multiply_adds += 2 + 1 + 1 + nt + 2 * nt * nt;  // w, sc, f, theta, P
    c.divisions += 3;
  }
  c.multiply_adds += nt * (nt - 1) / 2;  // symmetrise
  c.multiply_adds += m * nb;             // command
}

// ---------------------------------------------------------------------------------------------

struct CGeneratedParts {
  std::string command_body, observe_body, init_body;
  std::string description;  // header comment lines
};

// The frequency tracker (control/adaptive/frequency_tracker.h) is not generated: its refinement
// (refine = true, the default) is ident's FitTones, a Ceres Levenberg-Marquardt fit whose
// iterates and stopping test C cannot reproduce to 1e-9, and the tracked frequencies move every
// tone's phase, so any difference would grow without bound. Refused, saying what exports.
void CheckSineCosine(const SineCosineOptions& o) {
  if (o.track) {
    throw UsageError(
        "export controller: sincos.track: the C export supports fixed frequencies only; this "
        "design re-estimates them (frequency tracker, refined by a Ceres tone fit that C cannot "
        "reproduce): synthesize it again with `vibiso synthesize --method sincos --no-tracking` "
        "(and --frequencies if the model's tones are not the ones to cancel)");
  }
}

CGeneratedParts EmitSineCosine(CEmitter& e, const FeedforwardDesign& d, const SineCosineDesign& m,
                               const std::string& plant_unit, ControllerCost* cost) {
  CheckSineCosine(m.options);
  const ClearBoxSineCosine check(m.disturbance_free, d.fs, m.options);  // validates
  const long long tones = static_cast<long long>(m.options.frequencies_hz.size());
  EmitClearBox(e, m.disturbance_free, m.options.rls, 2 * tones, plant_unit, cost);
  e.Define("NTONES", tones);
  std::vector<double> omega;
  for (double f : m.options.frequencies_hz) omega.push_back(2.0 * M_PI * f / d.fs);
  e.DoubleArray("OMEGA", omega, "2 pi f_i / fs, rad/sample (the fixed tone frequencies)");
  e.State("double", "phase", tones, "phi_i of the next command, rad, in (-pi, pi]");
  e.State("real", "basis", 2 * tones, "b(k) = [cos phi_1; sin phi_1; ...] of the last command");
  CGeneratedParts g;
  const std::string R = e.Real();
  std::ostringstream c;
  c << "  int i;\n  (void)x;\n"
    << "  for (i = 0; i < NTONES; ++i) {\n"
    << "    double ph = s->phase[i];\n"
    << "    s->basis[2 * i] = (" << R << ")cos(ph);\n"
    << "    s->basis[2 * i + 1] = (" << R << ")sin(ph);\n"
    << "    ph += OMEGA[i];\n"
    << "    if (ph > PI) ph -= 2.0 * PI;\n"
    << "    if (ph <= -PI) ph += 2.0 * PI;\n"
    << "    s->phase[i] = ph;\n  }\n"
    << "  clear_box_command(s, s->basis, u);\n";
  g.command_body = c.str();
  g.observe_body = "  clear_box_observe(s, y, u_applied, s->basis, 1);\n";
  g.init_body =
      "  int i;\n  clear_box_init(s);\n  for (i = 0; i < NTONES; ++i) s->phase[i] = 0;\n"
      "  for (i = 0; i < 2 * NTONES; ++i) s->basis[i] = 0;\n";
  cost->per_sample.trig += 2 * tones;
  std::ostringstream desc;
  desc << "clear-box sine/cosine (Agrawal & Chen 2004, eqs. 16-18), fixed frequencies (Hz):";
  for (double f : m.options.frequencies_hz) desc << " " << CEmitter::DoubleLit(f);
  desc << "; RLS lambda_f = " << CEmitter::DoubleLit(m.options.rls.forgetting)
       << ". theta = vec(Psi) = [a_1; b_1; ...] starts at zero.";
  g.description = desc.str();
  return g;
}

CGeneratedParts EmitAdaptiveBasis(CEmitter& e, const FeedforwardDesign& d,
                                  const AdaptiveBasisDesign& m, const std::string& plant_unit,
                                  ControllerCost* cost) {
  const ClearBoxAdaptiveBasis lib(m.disturbance_free, d.fs, m.options);  // resolves the delays
  const std::vector<int>& delays = lib.delays();
  const long long q = m.disturbance_free.outputs();
  const long long n = static_cast<long long>(delays.size());
  const long long dmax = *std::max_element(delays.begin(), delays.end());
  EmitClearBox(e, m.disturbance_free, m.options.rls, n * q, plant_unit, cost);
  e.Define("NDELAYS", n);
  e.Define("DMAX", dmax);
  e.IntArray("DELAY", std::vector<long long>(delays.begin(), delays.end()),
             "basis delays Delta_i, samples (eq. 19)");
  e.State("real", "eta_hist", 2 * dmax * q, "eta(k), eta(k-1), ..., doubled ring buffer");
  e.State("int", "e_head", 0, "ring position of eta_hist");
  e.State("int", "valid_etas", 0, "exact etas stored (saturating)");
  e.State("real", "basis", n * q, "b(k) = [eta(k - Delta_1); ...] of the last command");
  CGeneratedParts g;
  g.command_body =
      "  int i, r;\n  (void)x;\n"
      "  for (i = 0; i < NDELAYS; ++i) {\n"
      "    for (r = 0; r < NQ; ++r) s->basis[i * NQ + r] = s->eta_hist[(s->e_head + DELAY[i] - 1) "
      "* NQ + r];\n"
      "  }\n"
      "  clear_box_command(s, s->basis, u);\n";
  g.observe_body =
      "  int r;\n"
      "  const int full = s->valid_etas >= DMAX + NP;\n"
      "  clear_box_observe(s, y, u_applied, s->basis, full);\n"
      "  if (s->f_steps > NP && s->valid_etas < COUNTER_CEILING) ++s->valid_etas;\n"
      "  s->e_head = (s->e_head + DMAX - 1) % DMAX;\n"
      "  for (r = 0; r < NQ; ++r) {\n"
      "    const " +
      e.Real() +
      " v = s->f_steps > NP ? s->eta[r] : 0;\n"
      "    s->eta_hist[s->e_head * NQ + r] = v;\n"
      "    s->eta_hist[(s->e_head + DMAX) * NQ + r] = v;\n  }\n";
  g.init_body =
      "  int i;\n  clear_box_init(s);\n"
      "  for (i = 0; i < 2 * DMAX * NQ; ++i) s->eta_hist[i] = 0;\n"
      "  for (i = 0; i < NDELAYS * NQ; ++i) s->basis[i] = 0;\n"
      "  s->e_head = 0;\n  s->valid_etas = 0;\n";
  std::ostringstream desc;
  desc << "clear-box adaptive basis (Agrawal & Chen 2004, eqs. 16, 17, 19), delays (samples):";
  for (int dl : delays) desc << " " << dl;
  desc << "; RLS lambda_f = " << CEmitter::DoubleLit(m.options.rls.forgetting)
       << ". theta = vec(Psi), Psi = [Psi_1 ... Psi_N] (m x N q), starts at zero.";
  g.description = desc.str();
  return g;
}

CGeneratedParts EmitMeLms(CEmitter& e, const FeedforwardDesign& d, const MeLmsDesign& m,
                          const std::string& plant_unit, ControllerCost* cost) {
  const auto lib = MakeController(d);  // validates
  const bool weighted = m.options.weighted();
  const long long r = lib->references();
  const long long mm = lib->actuators(), l = lib->sensors();
  const long long taps = m.options.taps, j = m.plant_fir.length();
  const long long cap = std::max(taps, j);
  const long long lm = l * mm, lmr = lm * r, mri = mm * r * taps;
  e.Define("NM", mm);
  e.Define("NL", l);
  e.Define("NR", r);
  e.Define("NI", taps);
  e.Define("NJ", j);
  e.Define("CAPX", cap);
  e.Define("NLM", lm);
  e.Define("NLMR", lmr);
  e.Define("NMRI", mri);
  Eigen::MatrixXd model(lm, j);
  for (long long t = 0; t < j; ++t) {
    model.col(t) =
        Eigen::Map<const Eigen::VectorXd>(m.plant_fir.taps[static_cast<std::size_t>(t)].data(), lm);
  }
  e.RealArray("MODEL", CFlatten(model),
              "plant model FIR C: column j = G_j (L x M, column-major), (L M) x J, " + plant_unit);
  const double mu = m.mu;
  if (m.options.normalized) {
    e.DefineReal("MU_N", mu, "normalized step mu_n");
    e.DefineReal("NLMS_DELTA", m.options.delta, "NLMS regulariser, (filtered-reference unit)^2");
  } else {
    e.DefineReal("STEP", 2.0 * mu, "2 mu, 1/(filtered-reference unit)^2");
  }
  e.DefineReal("LEAKAGE", m.options.leakage, "gamma, (filtered-reference unit)^2");
  e.State("real", "x_hist", 2 * cap * r, "reference history, doubled ring buffer, reference units");
  e.State("int", "x_pos", 0, "ring position of x_hist (newest)");
  e.State("real", "v_hist", 2 * taps * lmr, "filtered references r_{lm,rho}, doubled ring buffer");
  e.State("int", "v_pos", 0, "ring position of v_hist (newest)");
  e.State("real", "w", mri,
          "coefficients w, index m + M (rho + r i), actuator unit per reference unit");
  const std::string R = e.Real();
  long long sections = 0;
  if (weighted) {
    // The library's own filter (the same fs = 1 / dt and design) gives the coefficients, so the
    // generated recursion runs on the very numbers the library's does.
    const BandPassFilter band(
        {m.options.error_band_low_hz, m.options.error_band_high_hz, m.options.error_band_sections},
        1.0 / m.plant_fir.dt, 1);
    const BandPassSection bp = band.section();
    sections = band.sections();
    e.Define("NSEC", sections);
    e.DefineReal("BP_B0", bp.b0, "band-pass section b0 (b1 = 0, a0 = 1)");
    e.DefineReal("BP_B2", bp.b2, "band-pass section b2");
    e.DefineReal("BP_A1", bp.a1, "band-pass section a1");
    e.DefineReal("BP_A2", bp.a2, "band-pass section a2");
    e.State("real", "xf_s1", r * sections,
            "band-pass states of the references, channel c, section k at c + r k");
    e.State("real", "xf_s2", r * sections, "second band-pass states of the references");
    e.State("real", "ef_s1", l * sections,
            "band-pass states of the errors, channel c, section k at c + L k");
    e.State("real", "ef_s2", l * sections, "second band-pass states of the errors");
    e.State("real", "xf_hist", 2 * j * r,
            "band-passed references F(x), doubled ring buffer, reference units");
    e.State("int", "xf_pos", 0, "ring position of xf_hist (newest)");
    e.State("real", "ef", l, "band-passed errors F(eps)(k), sensor units");
    e.body()
        << "/* One sample of the band-pass cascade F on `channels` channels (transposed direct\n"
        << "   form II, as control/adaptive/band_filter.h): out = F(in). */\n"
        << "static void band_pass(" << R << "* s1, " << R << "* s2, const " << R << "* in, " << R
        << "* out, int channels) {\n"
        << "  int c, k;\n"
        << "  for (c = 0; c < channels; ++c) {\n"
        << "    " << R << " v = in[c];\n"
        << "    for (k = 0; k < NSEC; ++k) {\n"
        << "      const " << R << " y = BP_B0 * v + s1[c + channels * k];\n"
        << "      s1[c + channels * k] = -BP_A1 * y + s2[c + channels * k];\n"
        << "      s2[c + channels * k] = BP_B2 * v - BP_A2 * y;\n"
        << "      v = y;\n    }\n"
        << "    out[c] = v;\n  }\n}\n\n";
  }
  CGeneratedParts g;
  g.command_body =
      "  int a, rho, c, t;\n  const " + R + "* xw;\n  const " + R + "* xj;\n  " + R +
      " v;\n"
      "  s->x_pos = (s->x_pos == 0 ? CAPX : s->x_pos) - 1;\n"
      "  for (rho = 0; rho < NR; ++rho) {\n"
      "    s->x_hist[s->x_pos * NR + rho] = x[rho];\n"
      "    s->x_hist[(s->x_pos + CAPX) * NR + rho] = x[rho];\n  }\n"
      "  xw = s->x_hist + s->x_pos * NR;\n" +
      (weighted ? "  /* F(x)(k) into its own ring of J samples: the filtered references are\n"
                  "     formed from F(x) (F commutes with the model). */\n"
                  "  s->xf_pos = (s->xf_pos == 0 ? NJ : s->xf_pos) - 1;\n"
                  "  band_pass(s->xf_s1, s->xf_s2, x, s->xf_hist + s->xf_pos * NR, NR);\n"
                  "  for (rho = 0; rho < NR; ++rho) {\n"
                  "    s->xf_hist[(s->xf_pos + NJ) * NR + rho] = s->xf_hist[s->xf_pos * NR "
                  "+ rho];\n  }\n"
                  "  xj = s->xf_hist + s->xf_pos * NR;\n"
                  "  /* r(k) = [G_0 .. G_{J-1}] [F(x)(k) .. F(x)(k-J+1)] (eqs. 4-5, "
                  "weighted). */\n"
                : "  xj = xw;\n"
                  "  /* r(k) = [G_0 .. G_{J-1}] [x(k) .. x(k-J+1)] (eqs. 4-5). */\n") +
      "  s->v_pos = (s->v_pos == 0 ? NI : s->v_pos) - 1;\n"
      "  for (rho = 0; rho < NR; ++rho) {\n"
      "    for (c = 0; c < NLM; ++c) {\n"
      "      v = 0;\n"
      "      for (t = 0; t < NJ; ++t) v += MODEL[c + NLM * t] * xj[rho + NR * t];\n"
      "      s->v_hist[s->v_pos * NLMR + c + NLM * rho] = v;\n"
      "      s->v_hist[(s->v_pos + NI) * NLMR + c + NLM * rho] = v;\n    }\n  }\n"
      "  /* u(k) = W [x(k); ...; x(k-I+1)]. */\n"
      "  for (a = 0; a < NM; ++a) {\n"
      "    v = 0;\n"
      "    for (c = 0; c < NR * NI; ++c) v += s->w[a + NM * c] * xw[c];\n"
      "    u[a] = v;\n  }\n";
  std::ostringstream o;
  o << "  int l, c;\n  const " << R << "* win = s->v_hist + s->v_pos * NLMR;\n  " << R
    << " step;\n  (void)u_applied;\n";
  if (weighted) o << "  band_pass(s->ef_s1, s->ef_s2, y, s->ef, NL);\n";
  if (m.options.normalized) {
    o << "  {\n    " << R << " power = 0;\n"
      << "    for (c = 0; c < NL * NMRI; ++c) power += win[c] * win[c];\n"
      << "    step = MU_N / (NLMS_DELTA + LEAKAGE + power);\n  }\n";
  } else {
    o << "  step = STEP;\n";
  }
  if (m.options.leakage > 0.0) {
    o << "  {\n    const " << R << " leak = 1 - step * LEAKAGE;\n"
      << "    for (c = 0; c < NMRI; ++c) s->w[c] *= leak;\n  }\n";
  }
  if (weighted) {
    o << "  /* w <- w - step sum_l F(eps)_l r_l(k) (eq. 6 on the weighted cost), eps = y. */\n"
      << "  for (c = 0; c < NMRI; ++c) {\n"
      << "    " << R << " v = 0;\n"
      << "    for (l = 0; l < NL; ++l) v += win[l + NL * c] * s->ef[l];\n"
      << "    s->w[c] -= step * v;\n  }\n";
  } else {
    o << "  /* w <- w - step sum_l eps_l r_l(k) (eq. 6), eps = y. */\n"
      << "  for (c = 0; c < NMRI; ++c) {\n"
      << "    " << R << " v = 0;\n"
      << "    for (l = 0; l < NL; ++l) v += win[l + NL * c] * y[l];\n"
      << "    s->w[c] -= step * v;\n  }\n";
  }
  g.observe_body = o.str();
  g.init_body =
      "  int i;\n"
      "  for (i = 0; i < 2 * CAPX * NR; ++i) s->x_hist[i] = 0;\n"
      "  for (i = 0; i < 2 * NI * NLMR; ++i) s->v_hist[i] = 0;\n"
      "  for (i = 0; i < NMRI; ++i) s->w[i] = 0;\n"
      "  s->x_pos = 0;\n  s->v_pos = 0;\n";
  if (weighted) {
    g.init_body +=
        "  for (i = 0; i < NR * NSEC; ++i) {\n    s->xf_s1[i] = 0;\n    s->xf_s2[i] = 0;\n  }\n"
        "  for (i = 0; i < NL * NSEC; ++i) {\n    s->ef_s1[i] = 0;\n    s->ef_s2[i] = 0;\n  }\n"
        "  for (i = 0; i < 2 * NJ * NR; ++i) s->xf_hist[i] = 0;\n"
        "  for (i = 0; i < NL; ++i) s->ef[i] = 0;\n"
        "  s->xf_pos = 0;\n";
  }
  OperationCount& c = cost->per_sample;
  c.multiply_adds += lm * j * r + mm * r * taps + (l + 1) * mri;
  // The band-pass: 4 products per section and channel, on the r references and the L errors.
  if (weighted) c.multiply_adds += 4 * sections * (r + l);
  if (m.options.normalized) {
    c.multiply_adds += l * mri;
    c.divisions += 1;
  }
  if (m.options.leakage > 0.0) c.multiply_adds += 1 + mri;
  std::ostringstream desc;
  desc << "multiple-error (filtered-x) LMS (Agrawal & Chen 2004, eqs. 1-7)"
       << (m.options.normalized ? ", normalized" : "") << ": I = " << taps
       << " taps per (actuator, reference), plant model J = " << j << " taps; step "
       << (m.options.normalized ? "mu_n = " : "mu = ") << CEmitter::DoubleLit(mu) << ", leakage "
       << CEmitter::DoubleLit(m.options.leakage);
  if (weighted) {
    desc << "; error weighting: band-pass " << CEmitter::DoubleLit(m.options.error_band_low_hz)
         << " - " << CEmitter::DoubleLit(m.options.error_band_high_hz) << " Hz, " << sections
         << " second-order sections on the errors and the references";
  }
  desc << ". w starts at zero. Observe ignores u_applied (the library's gradient uses the "
          "command).";
  g.description = desc.str();
  return g;
}

CGeneratedParts EmitFdcb(CEmitter& e, const FeedforwardDesign& d,
                         const FrequencyDomainClearBoxDesign& m, ControllerCost* cost) {
  if (m.options.allocation != CancellationAllocationRule::kNone) {
    throw UsageError(
        "export controller: fdcb.allocation: the C export supports allocation = none, "
        "this design uses '" +
        ToString(m.options.allocation) + "'");
  }
  const FrequencyDomainClearBox lib(m.plant_response, d.fs, m.options);  // resolves batch, L_i
  const long long f = static_cast<long long>(m.options.frequencies_hz.size());
  const long long q = lib.sensors(), mm = lib.actuators();
  const long long batch = lib.batch(), settle = lib.settle(), period = batch + settle;
  const bool sync = lib.synchronous();
  const long long p = 2 * f + 1;
  e.Define("NF", f);
  e.Define("NQ", q);
  e.Define("NM", mm);
  e.Define("BATCH", batch);
  e.Define("SETTLE", settle);
  e.Define("PERIOD", period);
  e.DoubleArray("FREQ_HZ", m.options.frequencies_hz, "controlled frequencies f_i, Hz");
  e.DefineDouble("FS_HZ", d.fs, "sample rate, Hz");
  e.DefineDouble("TWO_OVER_N", 2.0 / static_cast<double>(batch), "2 / batch");
  std::vector<double> step_re, step_im, lre, lim;
  for (double fi : m.options.frequencies_hz) {
    // As the library's Rotator(f, fs, 1).
    const long double cycles = static_cast<long double>(fi) / static_cast<long double>(d.fs);
    const long double fraction = cycles - std::floor(cycles);
    const std::complex<double> z = std::polar(1.0, kExportTwoPi * static_cast<double>(fraction));
    step_re.push_back(z.real());
    step_im.push_back(z.imag());
  }
  e.DoubleArray("STEP_RE", step_re, "e^{i w_i}, real part");
  e.DoubleArray("STEP_IM", step_im, "e^{i w_i}, imaginary part");
  for (const Eigen::MatrixXcd& L : lib.learning_matrices()) {
    for (Eigen::Index i = 0; i < L.size(); ++i) {
      lre.push_back(L.data()[i].real());
      lim.push_back(L.data()[i].imag());
    }
  }
  e.RealArray("L_RE", lre,
              "learning matrices L_i (m x q, column-major, one after the other), real part, "
              "actuator unit per sensor unit");
  e.RealArray("L_IM", lim, "learning matrices L_i, imaginary part");
  e.State("real", "U_re", f * mm,
          "control phasors U_i(a) at index i + f a, real part, actuator units");
  e.State("real", "U_im", f * mm, "control phasors, imaginary part");
  e.State("double", "rot_re", f, "e^{i w_i k} for the next sample k, real part");
  e.State("double", "rot_im", f, "e^{i w_i k}, imaginary part");
  e.State("long long", "k", 0, "index of the sample the next command is for (k = 0 at init)");
  const std::string R = e.Real();
  std::ostringstream& b = e.body();
  b << "static double fraction_of_cycles(double f, long long k) {\n"
    << "  const long double cycles = (long double)f / (long double)FS_HZ * (long double)k;\n"
    << "  return (double)(cycles - floorl(cycles));\n}\n\n";
  std::ostringstream acc_init, accumulate, phasor;
  if (sync) {
    std::vector<long long> bins;
    for (double fi : m.options.frequencies_hz) {
      bins.push_back(static_cast<long long>(std::llround(fi * static_cast<double>(batch) / d.fs)));
    }
    e.IntArray("BIN", bins, "DFT bin of each tone over the batch (whole periods)");
    e.State("real", "X_re", f * q, "running DFT bin of tone i, channel c at i + f c, real part");
    e.State("real", "X_im", f * q, "running DFT bin, imaginary part");
    acc_init
        << "  for (i = 0; i < NF * NQ; ++i) {\n    s->X_re[i] = 0;\n    s->X_im[i] = 0;\n  }\n";
    accumulate << "    for (i = 0; i < NF; ++i) {\n"
               << "      const long long idx = ((long long)BIN[i] * n) % BATCH;\n"
               << "      const double ang = " << CEmitter::DoubleLit(kExportTwoPi)
               << " * (double)idx / (double)BATCH;\n"
               << "      const " << R << " cs = (" << R << ")cos(ang), sn = (" << R
               << ")sin(ang);\n"
               << "      for (c = 0; c < NQ; ++c) {\n"
               << "        s->X_re[i + NF * c] += y[c] * cs;\n"
               << "        s->X_im[i + NF * c] -= y[c] * sn;\n      }\n    }\n";
    phasor << "      const " << R << " yr = (" << R
           << ")(TWO_OVER_N * (double)s->X_re[i + NF * c]);\n"
           << "      const " << R << " yi = (" << R
           << ")(TWO_OVER_N * (double)s->X_im[i + NF * c]);\n"
           << "      s->Y_re[c] = yr * ref_re - yi * ref_im;\n"
           << "      s->Y_im[c] = yr * ref_im + yi * ref_re;\n";
    OperationCount& c = cost->per_sample;  // measured samples; the settle ones do less
    c.multiply_adds += f * (2 + 2 * q);
    c.divisions += f;
    c.trig += 2 * f;
    cost->per_repetition.multiply_adds += f * q * (2 + 4);
  } else {
    // The joint fit's R (as dsp/tone_phasor.cc makes it): coef = R^-1 R^-T Phi^T x, which is
    // R^-1 Q^T x since Q = Phi R^-1.
    Eigen::MatrixXd phi(batch, p);
    std::vector<double> w;
    for (long long i = 0; i < f; ++i) {
      const double wi = kExportTwoPi * m.options.frequencies_hz[static_cast<std::size_t>(i)] / d.fs;
      w.push_back(wi);
      for (long long k = 0; k < batch; ++k) {
        phi(k, 2 * i) = std::cos(wi * static_cast<double>(k));
        phi(k, 2 * i + 1) = std::sin(wi * static_cast<double>(k));
      }
    }
    phi.col(2 * f).setOnes();
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(phi);
    const Eigen::MatrixXd r = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
    e.Define("NPHI", p);
    e.DoubleArray("OMEGA", w, "2 pi f_i / fs, rad/sample");
    e.RealArray("RFIT", CFlatten(r),
                "R of the QR factorisation of the joint-fit basis [cos w_i n, sin w_i n, 1], "
                "(2 f + 1) square, column-major");
    e.State("real", "G", p * q, "running Phi^T y of the batch, entry j + (2 f + 1) c");
    acc_init << "  for (i = 0; i < NPHI * NQ; ++i) s->G[i] = 0;\n";
    accumulate << "    for (i = 0; i < NF; ++i) {\n"
               << "      const " << R << " cs = (" << R << ")cos(OMEGA[i] * (double)n);\n"
               << "      const " << R << " sn = (" << R << ")sin(OMEGA[i] * (double)n);\n"
               << "      for (c = 0; c < NQ; ++c) {\n"
               << "        s->G[2 * i + NPHI * c] += cs * y[c];\n"
               << "        s->G[2 * i + 1 + NPHI * c] += sn * y[c];\n      }\n    }\n"
               << "    for (c = 0; c < NQ; ++c) s->G[2 * NF + NPHI * c] += y[c];\n";
    phasor << "      const " << R << "* coef = t + NPHI * c;\n"
           << "      s->Y_re[c] = coef[2 * i] * ref_re + coef[2 * i + 1] * ref_im;\n"
           << "      s->Y_im[c] = coef[2 * i] * ref_im - coef[2 * i + 1] * ref_re;\n";
    OperationCount& c = cost->per_sample;
    c.multiply_adds += f * (1 + 2 * q);
    c.trig += 2 * f;
    cost->per_repetition.multiply_adds += q * p * (p - 1) + f * q * 4;
    cost->per_repetition.divisions += q * 2 * p;
  }
  e.State("real", "Y_re", q, "workspace: error phasor Y_i, real part");
  e.State("real", "Y_im", q, "workspace: error phasor Y_i, imaginary part");
  if (!sync) e.State("real", "t", p * q, "workspace: the joint fit's coefficients");

  b << "/* The repetition's end: the error phasors Y_i of the batch (referred to sample 0), then\n"
    << "   U_i <- U_i + L_i (0 - Y_i) (eq. 24 with full cancellation). */\n"
    << "static void update(" << e.prefix() << "_state* s, long long k0) {\n"
    << "  int i, c, a;\n";
  if (!sync) {
    b << "  int j, l;\n";
    b << "  for (c = 0; c < NQ; ++c) {\n"
      << "    " << R << "* t = s->t + NPHI * c;\n"
      << "    const " << R << "* g = s->G + NPHI * c;\n"
      << "    for (j = 0; j < NPHI; ++j) {\n"
      << "      " << R << " v = g[j];\n"
      << "      for (l = 0; l < j; ++l) v -= RFIT[l + NPHI * j] * t[l];\n"
      << "      t[j] = v / RFIT[j + NPHI * j];\n    }\n"
      << "    for (j = NPHI - 1; j >= 0; --j) {\n"
      << "      " << R << " v = t[j];\n"
      << "      for (l = j + 1; l < NPHI; ++l) v -= RFIT[j + NPHI * l] * t[l];\n"
      << "      t[j] = v / RFIT[j + NPHI * j];\n    }\n  }\n";
  }
  b << "  for (i = 0; i < NF; ++i) {\n"
    << "    const double ang = -" << CEmitter::DoubleLit(kExportTwoPi)
    << " * fraction_of_cycles(FREQ_HZ[i], k0);\n"
    << "    const " << R << " ref_re = (" << R << ")cos(ang), ref_im = (" << R << ")sin(ang);\n";
  if (!sync) b << "    const " << R << "* t = s->t;\n";
  b << "    for (c = 0; c < NQ; ++c) {\n";
  if (!sync) {
    // The phasor lines name coef = t + NPHI c.
  }
  b << phasor.str() << "    }\n"
    << "    for (a = 0; a < NM; ++a) {\n"
    << "      " << R << " dr = 0, di = 0;\n"
    << "      for (c = 0; c < NQ; ++c) {\n"
    << "        const " << R
    << " lr = L_RE[NM * NQ * i + a + NM * c], li = L_IM[NM * NQ * i + a + NM * c];\n"
    << "        dr += lr * -s->Y_re[c] - li * -s->Y_im[c];\n"
    << "        di += lr * -s->Y_im[c] + li * -s->Y_re[c];\n      }\n"
    << "      s->U_re[i + NF * a] += dr;\n"
    << "      s->U_im[i + NF * a] += di;\n    }\n  }\n";
  b << acc_init.str() << "}\n\n";
  // L_i e_i, and per tone the phase reference and the re-anchoring (a long double product and
  // quotient and a double product each).
  cost->per_repetition.multiply_adds += f * mm * q * 4 + 4 * f;
  cost->per_repetition.trig += 2 * f + 2 * f;  // phase reference and re-anchor
  cost->per_repetition.divisions += 2 * f;     // the two long double divisions
  cost->repetition_samples = period;

  CGeneratedParts g;
  g.command_body =
      "  int a, i;\n  (void)x;\n"
      "  for (a = 0; a < NM; ++a) {\n"
      "    " +
      R +
      " v = 0;\n"
      "    for (i = 0; i < NF; ++i) v += s->U_re[i + NF * a] * (" +
      R + ")s->rot_re[i] - s->U_im[i + NF * a] * (" + R +
      ")s->rot_im[i];\n"
      "    u[a] = v;\n  }\n";
  std::ostringstream o;
  o << "  int i, c;\n  const long long position = s->k % PERIOD;\n  (void)u_applied;\n"
    << "  if (position >= SETTLE) {\n"
    << "    const long long n = position - SETTLE;\n"
    << accumulate.str() << "  }\n"
    << "  ++s->k;\n"
    << "  for (i = 0; i < NF; ++i) {\n"
    << "    const double re = s->rot_re[i] * STEP_RE[i] - s->rot_im[i] * STEP_IM[i];\n"
    << "    const double im = s->rot_re[i] * STEP_IM[i] + s->rot_im[i] * STEP_RE[i];\n"
    << "    s->rot_re[i] = re;\n    s->rot_im[i] = im;\n  }\n"
    << "  if (position == PERIOD - 1) {\n"
    << "    update(s, s->k - BATCH);\n"
    << "    /* Re-anchor the rotators once per repetition (the products drift ~1e-16 a sample). "
       "*/\n"
    << "    for (i = 0; i < NF; ++i) {\n"
    << "      const double ang = " << CEmitter::DoubleLit(kExportTwoPi)
    << " * fraction_of_cycles(FREQ_HZ[i], s->k);\n"
    << "      s->rot_re[i] = cos(ang);\n      s->rot_im[i] = sin(ang);\n    }\n  }\n";
  g.observe_body = o.str();
  g.init_body =
      "  int i;\n"
      "  for (i = 0; i < NF * NM; ++i) {\n    s->U_re[i] = 0;\n    s->U_im[i] = 0;\n  }\n"
      "  for (i = 0; i < NF; ++i) {\n    s->rot_re[i] = 1;\n    s->rot_im[i] = 0;\n  }\n"
      "  s->k = 0;\n" +
      acc_init.str();
  cost->per_sample.multiply_adds += 2 * f * mm + 4 * f;  // command, rotators
  std::ostringstream desc;
  desc << "frequency-domain clear box (Agrawal & Chen 2004, sec. 3.3), frequencies (Hz):";
  for (double fi : m.options.frequencies_hz) desc << " " << CEmitter::DoubleLit(fi);
  desc << "; repetition = settle " << settle << " + batch " << batch << " = " << period
       << " samples; phasors by " << (sync ? "DFT bins (whole periods)" : "the joint fit")
       << "; learning law " << ToString(m.options.learning.law) << ", gain "
       << CEmitter::DoubleLit(m.options.learning.gain)
       << "; allocation none. Phases refer to sample k = 0, the first command after init.";
  g.description = desc.str();
  return g;
}

CGeneratedParts EmitAdjoint(CEmitter& e, const FeedforwardDesign& d, const AdjointRcDesign& m,
                            const std::string& plant_unit, ControllerCost* cost) {
  if (m.options.form != AdjointForm::kCausal) {
    throw UsageError(
        "export controller: adjoint.form: the C export supports the causal form, "
        "this design uses '" +
        ToString(m.options.form) + "'");
  }
  const AdjointRepetitiveController lib(m.plant_fir, d.fs, m.options);  // resolves J
  const long long n = lib.period(), j = lib.taps();
  const long long q = lib.sensors(), mm = lib.actuators();
  e.Define("NPERIOD", n);
  e.Define("NJ", j);
  e.Define("NQ", q);
  e.Define("NM", mm);
  // As the library: bW = b [G_0^T ... G_{J-1}^T], m x q J.
  Eigen::MatrixXd bw(mm, q * j);
  for (long long i = 0; i < j; ++i) {
    bw.middleCols(i * q, q) =
        m.options.gain * m.plant_fir.taps[static_cast<std::size_t>(i)].transpose();
  }
  e.RealArray("BW", CFlatten(bw),
              "b [G_0^T ... G_{J-1}^T] (eq. 6), m x q J column-major, actuator unit per sensor "
              "unit (b times the transposed " +
                  plant_unit + ")");
  e.State("real", "y_ring", 2 * n * q,
          "y over the last period, doubled ring buffer (column t mod N "
          "and t mod N + N), sensor units");
  e.State("real", "u_ring", n * mm, "u_applied(t - N) at column t mod N, actuator units");
  e.State("int", "idx", 0, "t mod N for the next command");
  CGeneratedParts g;
  const std::string R = e.Real();
  g.command_body = "  int a, c;\n  const " + R +
                   "* window = s->y_ring + s->idx * NQ;\n  (void)x;\n"
                   "  /* u(t) = u(t - N) - b sum_i G_i^T y(t - N + i) (eq. 6, causal). */\n"
                   "  for (a = 0; a < NM; ++a) {\n"
                   "    " +
                   R +
                   " v = s->u_ring[s->idx * NM + a];\n"
                   "    for (c = 0; c < NQ * NJ; ++c) v -= BW[a + NM * c] * window[c];\n"
                   "    u[a] = v;\n"
                   "    s->u_ring[s->idx * NM + a] = v;\n  }\n";
  g.observe_body =
      "  int r;\n"
      "  for (r = 0; r < NQ; ++r) {\n"
      "    s->y_ring[s->idx * NQ + r] = y[r];\n"
      "    s->y_ring[(s->idx + NPERIOD) * NQ + r] = y[r];\n  }\n"
      "  for (r = 0; r < NM; ++r) s->u_ring[s->idx * NM + r] = u_applied[r];\n"
      "  s->idx = (s->idx + 1) % NPERIOD;\n";
  g.init_body =
      "  int i;\n"
      "  for (i = 0; i < 2 * NPERIOD * NQ; ++i) s->y_ring[i] = 0;\n"
      "  for (i = 0; i < NPERIOD * NM; ++i) s->u_ring[i] = 0;\n"
      "  s->idx = 0;\n";
  cost->per_sample.multiply_adds += mm * q * j;
  std::ostringstream desc;
  desc << "adjoint MIMO repetitive control (Hatonen et al. 2007, eq. 6), causal form: period N = "
       << n << " samples, J = " << j << " taps, gain b = " << CEmitter::DoubleLit(m.options.gain)
       << ". The internal model's memory u(t - N) is the command as applied.";
  g.description = desc.str();
  return g;
}

CGeneratedParts EmitLqff(CEmitter& e, const LqffDesign& m, ControllerCost* cost) {
  const LqffControllerData& c = m.controller;
  const LqffController lib(c);  // validates
  const long long n = c.Ad.rows(), q = c.Cy.rows(), orders = c.g.size();
  e.Define("NS", n);
  e.Define("NQ", q);
  e.Define("NORD", orders);
  e.Define("COUNTER_CEILING", kCExportCounterCeiling);
  e.DefineDouble("DT", c.dt, "sample time, s");
  std::string states;
  for (std::size_t i = 0; i < m.state_names.size(); ++i) {
    states += (i > 0 ? ", " : "") + m.state_names[i] + " [" +
              (i < m.state_units.size() ? m.state_units[i] : std::string()) + "]";
  }
  e.RealArray("AD", CFlatten(c.Ad), "Ad (ZOH of A), n x n column-major; states: " + states);
  e.RealArray("BD", CFlatten(c.Bd), "Bd, state units per " + m.input_unit);
  e.RealArray("ED", CFlatten(c.Ed), "Ed, state units per " + m.disturbance_unit);
  e.RealArray("KF", CFlatten(c.K),
              "K, the feedback gain (u = -K x), " + m.input_unit + " per state unit");
  e.RealArray("GF", CFlatten(c.g), "g, feedforward gains on w, w', ..., w^(R) (eq. 35)");
  e.RealArray("LP", CFlatten(c.L),
              "L, predictor gain, n x q column-major, state units per sensor unit");
  e.RealArray("CY", CFlatten(c.Cy), "Cy, sensor model, q x n column-major");
  e.RealArray("DY", CFlatten(c.Dy), "Dy, sensors' dependence on the design input");
  e.RealArray("FY", CFlatten(c.Fy), "Fy, sensors' dependence on w");
  e.RealArray("CROW", CFlatten(c.current_row), "the actuator command's dependence on the state");
  e.DefineReal("CURRENT_INPUT", c.current_input, "the actuator command per design input");
  e.State("real", "xh", n, "state estimate, state units");
  e.State("real", "next", n, "workspace: the next estimate");
  e.State("real", "innov", q, "workspace: the innovation, sensor units");
  e.State("real", "history", orders, "w(k), w(k-1), ..., w(k-R), " + m.disturbance_unit);
  e.State("real", "deriv", orders, "w and its backward-difference derivatives");
  e.State("real", "w", 0, "the reference w(k) of the last command");
  e.State("real", "u_design", 0, "the design input of the last command, " + m.input_unit);
  e.State("int", "seen", 0, "references seen (saturating)");
  const std::string R = e.Real();
  CGeneratedParts g;
  std::ostringstream cmd;
  cmd << "  int j, r;\n  " << R << " v;\n"
      << "  for (j = NORD - 1; j > 0; --j) s->history[j] = s->history[j - 1];\n"
      << "  s->history[0] = x[0];\n  s->w = x[0];\n"
      << "  if (s->seen < COUNTER_CEILING) ++s->seen;\n"
      << "  /* Backward differences, zero until r + 1 samples have been seen. */\n"
      << "  s->deriv[0] = s->w;\n"
      << "  for (r = 1; r < NORD; ++r) {\n"
      << "    double sum = 0.0, binomial = 1.0;\n"
      << "    if (s->seen <= r) {\n      s->deriv[r] = 0;\n      continue;\n    }\n"
      << "    for (j = 0; j <= r; ++j) {\n"
      << "      sum += ((j % 2) ? -binomial : binomial) * (double)s->history[j];\n"
      << "      binomial = binomial * (double)(r - j) / (double)(j + 1);\n    }\n"
      << "    s->deriv[r] = (" << R << ")(sum / pow(DT, (double)r));\n  }\n"
      << "  v = 0;\n  for (j = 0; j < NS; ++j) v += KF[j] * s->xh[j];\n"
      << "  s->u_design = -v;\n"
      << "  v = 0;\n  for (j = 0; j < NORD; ++j) v += GF[j] * s->deriv[j];\n"
      << "  s->u_design += v;\n"
      << "  v = 0;\n  for (j = 0; j < NS; ++j) v += CROW[j] * s->xh[j];\n"
      << "  u[0] = v + CURRENT_INPUT * s->u_design;\n";
  g.command_body = cmd.str();
  std::ostringstream obs;
  obs << "  int i, j;\n  " << R << " v;\n";
  if (c.current_state >= 0) {
    obs << "  s->xh[" << c.current_state << "] = u_applied[0];  /* the actuator current state */\n";
  } else if (c.current_input != 0.0) {
    obs << "  /* What the plant received, so saturation is seen by the estimate. */\n"
        << "  v = 0;\n  for (j = 0; j < NS; ++j) v += CROW[j] * s->xh[j];\n"
        << "  s->u_design = (u_applied[0] - v) / CURRENT_INPUT;\n";
    cost->per_sample.multiply_adds += n;
    cost->per_sample.divisions += 1;
  } else {
    obs << "  (void)u_applied;\n";
  }
  obs << "  for (i = 0; i < NQ; ++i) {\n"
      << "    v = y[i];\n"
      << "    for (j = 0; j < NS; ++j) v -= CY[i + NQ * j] * s->xh[j];\n"
      << "    s->innov[i] = v - (DY[i] * s->u_design + FY[i] * s->w);\n  }\n"
      << "  for (i = 0; i < NS; ++i) {\n"
      << "    v = 0;\n"
      << "    for (j = 0; j < NS; ++j) v += AD[i + NS * j] * s->xh[j];\n"
      << "    v += BD[i] * s->u_design + ED[i] * s->w;\n"
      << "    for (j = 0; j < NQ; ++j) v += LP[i + NS * j] * s->innov[j];\n"
      << "    s->next[i] = v;\n  }\n"
      << "  for (i = 0; i < NS; ++i) s->xh[i] = s->next[i];\n";
  g.observe_body = obs.str();
  g.init_body =
      "  int i;\n"
      "  for (i = 0; i < NS; ++i) {\n    s->xh[i] = 0;\n    s->next[i] = 0;\n  }\n"
      "  for (i = 0; i < NQ; ++i) s->innov[i] = 0;\n"
      "  for (i = 0; i < NORD; ++i) {\n    s->history[i] = 0;\n    s->deriv[i] = 0;\n  }\n"
      "  s->w = 0;\n  s->u_design = 0;\n  s->seen = 0;\n";
  OperationCount& k = cost->per_sample;
  for (long long r = 1; r < orders; ++r) {
    k.multiply_adds += 2 * (r + 1);
    k.divisions += (r + 1) + 1;
    k.powers += 1;
  }
  k.multiply_adds += n + orders + n + 1;                     // command
  k.multiply_adds += q * n + 2 * q + n * n + 2 * n + n * q;  // observe
  std::ostringstream desc;
  desc << "LQR + preview feedforward (Hampton et al. 1992), model " << m.model << ": n = " << n
       << " states (" << states << "), q = " << q << " sensors, R = " << orders - 1
       << " derivatives of the reference w [" << m.disturbance_unit << "]; u = " << m.input_unit
       << (c.current_state >= 0 ? " (the current state is set from u_applied)" : "") << ".";
  g.description = desc.str();
  return g;
}

}  // namespace

std::string ToString(CPrecision precision) {
  return precision == CPrecision::kFloat ? "float" : "double";
}

CPrecision CPrecisionFromString(const std::string& name, const std::string& what) {
  if (name == "double") return CPrecision::kDouble;
  if (name == "float") return CPrecision::kFloat;
  throw UsageError(what + ": expected double or float, got '" + name + "'");
}

nlohmann::json OperationCount::ToJson() const {
  return {{"multiply_adds", multiply_adds},
          {"divisions", divisions},
          {"square_roots", square_roots},
          {"trig", trig},
          {"powers", powers}};
}

nlohmann::json ControllerCost::ToJson() const {
  return {{"per_sample", per_sample.ToJson()},        {"per_repetition", per_repetition.ToJson()},
          {"repetition_samples", repetition_samples}, {"state_bytes", state_bytes},
          {"constant_bytes", constant_bytes},         {"note", note}};
}

bool IsCIdentifier(const std::string& name) {
  if (name.empty() || name.size() > 48) return false;
  if (!(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_')) return false;
  for (char ch : name) {
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) return false;
  }
  for (const char* k : kCExportKeywords) {
    if (name == k) return false;
  }
  return true;
}

GeneratedC GenerateControllerC(const FeedforwardDesign& d, const CExportOptions& options) {
  if (!IsCIdentifier(options.name)) {
    throw UsageError(
        "--name: expected a C identifier ([A-Za-z_][A-Za-z0-9_]*, at most 48 "
        "characters, not a keyword), got '" +
        options.name + "'");
  }
  CEmitter e(options.name, options.precision);
  ControllerCost cost;
  // The unit of the plant's gains (sensor per actuator) when every channel agrees.
  std::string plant_unit = "sensor unit per actuator unit";
  auto all_same = [](const std::vector<std::string>& u) {
    return !u.empty() &&
           std::all_of(u.begin(), u.end(), [&](const std::string& x) { return x == u[0]; });
  };
  if (all_same(d.sensor_units) && all_same(d.actuator_units)) {
    const std::string ratio = RatioUnit(d.sensor_units[0], d.actuator_units[0]);
    plant_unit = ratio.empty()
                     ? "dimensionless (" + d.sensor_units[0] + " per " + d.actuator_units[0] + ")"
                     : ratio;
  }
  CGeneratedParts g;
  switch (d.method()) {
    case FeedforwardMethod::kSineCosine:
      g = EmitSineCosine(e, d, std::get<SineCosineDesign>(d.method_design), plant_unit, &cost);
      break;
    case FeedforwardMethod::kAdaptiveBasis:
      g = EmitAdaptiveBasis(e, d, std::get<AdaptiveBasisDesign>(d.method_design), plant_unit,
                            &cost);
      break;
    case FeedforwardMethod::kMeLms:
      g = EmitMeLms(e, d, std::get<MeLmsDesign>(d.method_design), plant_unit, &cost);
      break;
    case FeedforwardMethod::kFrequencyDomainClearBox:
      g = EmitFdcb(e, d, std::get<FrequencyDomainClearBoxDesign>(d.method_design), &cost);
      break;
    case FeedforwardMethod::kAdjoint:
      g = EmitAdjoint(e, d, std::get<AdjointRcDesign>(d.method_design), plant_unit, &cost);
      break;
    case FeedforwardMethod::kLqff:
      g = EmitLqff(e, std::get<LqffDesign>(d.method_design), &cost);
      break;
  }
  cost.state_bytes = e.state_bytes();
  cost.constant_bytes = e.constant_bytes();
  cost.note =
      "multiply_adds count multiplications (each with its addition); per_sample is the "
      "steady state with adaptation on" +
      std::string(d.method() == FeedforwardMethod::kFrequencyDomainClearBox
                      ? ", for a measured sample; per_repetition is the update at each "
                        "repetition's end"
                      : "");
  const auto lib = MakeController(d);
  const std::string P = options.name;
  std::string guard = P;
  for (char& ch : guard) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  guard += "_H_";
  const std::string R = e.Real();

  std::ostringstream h;
  h << "/* " << P << ".h: generated by `vibiso export controller` from a vibiso.ff design.\n"
    << " *\n"
    << " * Method: " << ToString(d.method()) << ". " << g.description << "\n"
    << " * Sample rate fs = " << CEmitter::DoubleLit(d.fs) << " Hz.\n"
    << " * u (" << lib->actuators() << "): " << CUnits(d.actuator_names, d.actuator_units) << "\n"
    << " * y (" << lib->sensors() << "): " << CUnits(d.sensor_names, d.sensor_units) << "\n";
  if (const auto* melms = std::get_if<MeLmsDesign>(&d.method_design)) {
    h << " * x (" << lib->references()
      << "): " << CUnits(melms->reference_names, melms->reference_units) << "\n";
  } else if (const auto* lq = std::get_if<LqffDesign>(&d.method_design)) {
    h << " * x (1): the disturbance reference w, " << lq->disturbance_name << " ["
      << lq->disturbance_unit << "]\n";
  } else {
    h << " * x: not used (the method needs no reference; pass NULL or any pointer)\n";
  }
  h << " *\n"
    << " * Calling order, each sample k (as the library's FeedforwardController):\n"
    << " *   " << P << "_command(&s, x(k), u(k));      u(k) from data up to k - 1 and x(k)\n"
    << " *   apply u(k) (after your limits), measure y(k)\n"
    << " *   " << P
    << "_observe(&s, y(k), u_applied(k));  adapts (lqff: estimates) on y(k), the applied u(k)\n"
    << " * " << P << "_init(&s) starts from rest (adapted coefficients and state zero, k = 0).\n"
    << " *\n"
    << " * Cost (" << ToString(options.precision) << "): per sample "
    << cost.per_sample.multiply_adds << " multiply-adds, " << cost.per_sample.divisions
    << " divisions, " << cost.per_sample.square_roots << " square roots, " << cost.per_sample.trig
    << " cos/sin, " << cost.per_sample.powers << " pow;\n";
  if (cost.repetition_samples > 0) {
    h << " *   per repetition (" << cost.repetition_samples << " samples) in addition "
      << cost.per_repetition.multiply_adds << " multiply-adds, " << cost.per_repetition.divisions
      << " divisions, " << cost.per_repetition.trig << " cos/sin;\n";
  }
  h << " *   state " << cost.state_bytes << " bytes (" << P << "_state), constants "
    << cost.constant_bytes << " bytes.\n"
    << " *   (" << cost.note << ".)\n"
    << " * Needs math.h only; no allocation.\n"
    << " */\n"
    << "#ifndef " << guard << "\n#define " << guard << "\n\n"
    << "typedef " << ToString(options.precision) << " " << R << ";\n\n"
    << "#define " << guard.substr(0, guard.size() - 3) << "_ACTUATORS " << lib->actuators() << "\n"
    << "#define " << guard.substr(0, guard.size() - 3) << "_SENSORS " << lib->sensors() << "\n"
    << "#define " << guard.substr(0, guard.size() - 3) << "_REFERENCES " << lib->references()
    << "\n\n"
    << e.StructText() << "\n"
    << "void " << P << "_init(" << P << "_state* s);\n"
    << "/* x: " << lib->references() << " references (may be NULL when 0); u: out, "
    << lib->actuators() << " actuator commands. */\n"
    << "void " << P << "_command(" << P << "_state* s, const " << R << "* x, " << R << "* u);\n"
    << "/* y: " << lib->sensors() << " sensors at k; u_applied: the " << lib->actuators()
    << " commands as applied at k. */\n"
    << "void " << P << "_observe(" << P << "_state* s, const " << R << "* y, const " << R
    << "* u_applied);\n\n"
    << "#endif /* " << guard << " */\n";

  std::ostringstream c;
  c << "/* " << P << ".c: generated by `vibiso export controller`; see " << options.header_name
    << ". */\n"
    << "#include \"" << options.header_name << "\"\n\n#include <math.h>\n\n"
    << "#define PI 3.141592653589793\n"
    << e.SourceBody() << "void " << P << "_init(" << P << "_state* s) {\n"
    << g.init_body << "}\n\n"
    << "void " << P << "_command(" << P << "_state* s, const " << R << "* x, " << R << "* u) {\n"
    << g.command_body << "}\n\n"
    << "void " << P << "_observe(" << P << "_state* s, const " << R << "* y, const " << R
    << "* u_applied) {\n"
    << g.observe_body << "}\n";
  return {h.str(), c.str(), cost};
}

}  // namespace vibiso
