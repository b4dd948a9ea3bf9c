#include "vibiso/control/feedforward_file.h"

#include <cmath>

#include "vibiso/core/error.h"
#include "vibiso/ident/model_groups.h"
#include "vibiso/io/atomic_output.h"
#include "vibiso/io/hdf5_util.h"
#include "vibiso/io/schemas.h"

namespace vibiso {
namespace {

constexpr const char* kMethodNames[] = {"melms", "sincos", "basis"};

Eigen::VectorXd ToVector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}
std::vector<double> FromVector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

void WriteRls(const h5::Group& g, const RlsOptions& r) {
  g.SetDouble("forgetting", r.forgetting);
  g.SetDouble("initial_covariance", r.initial_covariance);
  g.SetDouble("regularization", r.regularization);
  g.SetDouble("automatic_gain", r.automatic_gain);
}
RlsOptions ReadRls(const h5::Group& g) {
  RlsOptions r;
  r.forgetting = g.GetDouble("forgetting");
  r.initial_covariance = g.GetDouble("initial_covariance");
  r.regularization = g.GetDouble("regularization");
  r.automatic_gain = g.GetDouble("automatic_gain");
  return r;
}

void WriteLms(const h5::File& f, const FeedforwardDesign& d) {
  h5::Group g = f.CreateGroup("melms");
  g.SetString(
      "description",
      "multiple-error LMS (Agrawal & Chen 2004, eqs. 1-7): controller FIR of `taps` taps per "
      "actuator and reference; plant_fir is the controller's plant model C");
  const MeLmsOptions& o = d.lms;
  g.SetInt("taps", o.taps);
  g.SetDouble("mu", d.mu);
  g.SetDouble("mu_option", o.mu);
  g.SetDouble("mu_fraction", o.mu_fraction);
  g.SetDouble("leakage", o.leakage);
  g.SetInt("normalized", o.normalized ? 1 : 0);
  g.SetDouble("normalized_mu", o.normalized_mu);
  g.SetDouble("delta", o.delta);
  g.SetInt("bound_samples", o.bound_samples);
  g.SetDouble("error_band_low_hz", o.error_band_low_hz);
  g.SetDouble("error_band_high_hz", o.error_band_high_hz);
  g.SetInt("error_band_sections", o.error_band_sections);
  g.SetDouble("model_scale", d.model_scale);
  g.SetInt("model_delay", d.model_delay);
  g.SetString("plant_fir_source", d.plant_fir_source);
  g.SetStrings("reference_names", d.reference_names);
  g.SetStrings("reference_units", d.reference_units);
  std::vector<std::string> pair_units;
  for (const auto& ou : d.sensor_units) {
    for (const auto& iu : d.actuator_units) pair_units.push_back(ou + "/" + iu);
  }
  WriteFirGroup(g, "plant_fir", *d.plant_fir, PairNames(d.sensor_names, d.actuator_names),
                pair_units, "the controller's plant model C, after any deliberate model error");
  if (d.bound) {
    h5::Group b = g.CreateGroup("step_bound");
    b.SetString("description",
                "eq. (7): lambda_max and trace of the filtered-reference correlation matrix R on "
                "the design log's reference; 0 < mu < 1/lambda_max");
    b.SetDouble("lambda_max", d.bound->lambda_max);
    b.SetDouble("trace", d.bound->trace);
    b.SetDouble("mu_max_eigen", d.bound->mu_max_eigen);
    b.SetDouble("mu_max_trace", d.bound->mu_max_trace);
    b.SetInt("samples_used", d.bound->samples_used);
    b.SetString("log", d.bound_log);
  }
}

void ReadLms(const h5::File& f, FeedforwardDesign* d) {
  h5::Group g = f.OpenGroup("melms");
  MeLmsOptions& o = d->lms;
  o.taps = static_cast<int>(g.GetInt("taps"));
  d->mu = g.GetDouble("mu");
  o.mu = g.GetDouble("mu_option");
  o.mu_fraction = g.GetDouble("mu_fraction");
  o.leakage = g.GetDouble("leakage");
  o.normalized = g.GetInt("normalized") != 0;
  o.normalized_mu = g.GetDouble("normalized_mu");
  o.delta = g.GetDouble("delta");
  o.bound_samples = g.GetInt("bound_samples");
  o.error_band_low_hz = g.GetDouble("error_band_low_hz");
  o.error_band_high_hz = g.GetDouble("error_band_high_hz");
  o.error_band_sections = static_cast<int>(g.GetInt("error_band_sections"));
  std::string why;
  if (!o.IsValid(&why)) throw InputError(g.Where() + ": " + why);
  d->model_scale = g.GetDouble("model_scale");
  d->model_delay = static_cast<int>(g.GetInt("model_delay"));
  d->plant_fir_source = g.GetString("plant_fir_source");
  d->reference_names = g.GetStrings("reference_names");
  d->reference_units = g.GetStrings("reference_units");
  d->plant_fir = ReadFirGroup(g, "plant_fir", static_cast<Eigen::Index>(d->sensor_names.size()),
                              static_cast<Eigen::Index>(d->actuator_names.size()));
  if (g.HasGroup("step_bound")) {
    h5::Group b = g.OpenGroup("step_bound");
    LmsStepBound sb;
    sb.lambda_max = b.GetDouble("lambda_max");
    sb.trace = b.GetDouble("trace");
    sb.mu_max_eigen = b.GetDouble("mu_max_eigen");
    sb.mu_max_trace = b.GetDouble("mu_max_trace");
    sb.samples_used = b.GetInt("samples_used");
    d->bound = sb;
    d->bound_log = b.GetString("log");
  }
}

void WriteBasisOptions(const h5::Group& g, const AdaptiveBasisOptions& o) {
  h5::Group b = g.CreateGroup("basis");
  b.SetString("description", "adaptive basis of delayed eta, eq. (19); delays in samples");
  Eigen::VectorXd delays(static_cast<Eigen::Index>(o.delays.size()));
  for (size_t i = 0; i < o.delays.size(); ++i) delays(static_cast<Eigen::Index>(i)) = o.delays[i];
  b.WriteVector("delays", delays);
  b.SetInt("count", o.count);
  b.SetInt("frequencies", o.frequencies);
  b.SetDouble("band_hz", o.band_hz);
  b.SetInt("offset", o.offset);
  WriteRls(b, o.rls);
}

void ReadBasisOptions(const h5::Group& g, FeedforwardDesign* d) {
  h5::Group b = g.OpenGroup("basis");
  AdaptiveBasisOptions& o = d->basis;
  const Eigen::VectorXd delays = b.ReadVector("delays");
  o.delays.clear();
  for (Eigen::Index i = 0; i < delays.size(); ++i) {
    if (delays(i) != std::round(delays(i))) {
      throw InputError(b.Where() + "/delays: expected whole numbers of samples");
    }
    o.delays.push_back(static_cast<int>(delays(i)));
  }
  o.count = static_cast<int>(b.GetInt("count"));
  o.frequencies = static_cast<int>(b.GetInt("frequencies"));
  o.band_hz = b.GetDouble("band_hz");
  o.offset = static_cast<int>(b.GetInt("offset"));
  o.rls = ReadRls(b);
  std::string why;
  if (!o.IsValid(&why)) throw InputError(b.Where() + ": " + why);
}

void WriteClearBox(const h5::File& f, const FeedforwardDesign& d) {
  h5::Group g = f.CreateGroup("clearbox");
  g.SetString("description",
              "time-domain clear box (Agrawal & Chen 2004, sec. 3.2): the disturbance-free ARX "
              "computes eta(k) (eq. 16); u_f = Psi b(k) with Psi by RLS on eq. (17)");
  WriteArxGroup(g, "disturbance_free", *d.disturbance_free,
                "disturbance-free ARX, eq. (15): alpha = [alpha_1 ... alpha_p] (q x pq), beta = "
                "[beta_1 ... beta_p] (q x pm)");
  if (d.method == FeedforwardMethod::kSineCosine) {
    const SineCosineOptions& o = d.sincos;
    h5::Group s = g.CreateGroup("sincos");
    s.SetString("description", "sine/cosine basis at the tracked frequencies, eq. (18)");
    s.WriteVector("frequencies_hz", ToVector(o.frequencies_hz));
    s.SetInt("tones", o.tones);
    s.SetInt("track", o.track ? 1 : 0);
    WriteRls(s, o.rls);
    s.SetDouble("update_interval_s", o.tracker.update_interval_s);
    s.SetDouble("window_s", o.tracker.window_s);
    s.SetInt("zero_padding", o.tracker.zero_padding);
    s.SetDouble("min_hz", o.tracker.min_hz);
    s.SetDouble("max_hz", o.tracker.max_hz);
    s.SetDouble("min_separation_hz", o.tracker.min_separation_hz);
    s.SetInt("refine", o.tracker.refine ? 1 : 0);
  } else {
    WriteBasisOptions(g, d.basis);
  }
}

void ReadClearBox(const h5::File& f, FeedforwardDesign* d) {
  h5::Group g = f.OpenGroup("clearbox");
  d->disturbance_free =
      ReadArxGroup(g, "disturbance_free", static_cast<Eigen::Index>(d->sensor_names.size()),
                   static_cast<Eigen::Index>(d->actuator_names.size()));
  std::string why;
  if (d->method == FeedforwardMethod::kSineCosine) {
    h5::Group s = g.OpenGroup("sincos");
    SineCosineOptions& o = d->sincos;
    o.frequencies_hz = FromVector(s.ReadVector("frequencies_hz"));
    o.tones = static_cast<int>(s.GetInt("tones"));
    o.track = s.GetInt("track") != 0;
    o.rls = ReadRls(s);
    o.tracker.update_interval_s = s.GetDouble("update_interval_s");
    o.tracker.window_s = s.GetDouble("window_s");
    o.tracker.zero_padding = static_cast<int>(s.GetInt("zero_padding"));
    o.tracker.min_hz = s.GetDouble("min_hz");
    o.tracker.max_hz = s.GetDouble("max_hz");
    o.tracker.min_separation_hz = s.GetDouble("min_separation_hz");
    o.tracker.refine = s.GetInt("refine") != 0;
    if (!o.IsValid(d->fs, &why)) throw InputError(s.Where() + ": " + why);
  } else {
    ReadBasisOptions(g, d);
  }
}

}  // namespace

std::string ToString(FeedforwardMethod method) { return kMethodNames[static_cast<int>(method)]; }

FeedforwardMethod FeedforwardMethodFromString(const std::string& name, const std::string& what) {
  for (int i = 0; i < 3; ++i) {
    if (name == kMethodNames[i]) return static_cast<FeedforwardMethod>(i);
  }
  throw UsageError(what + ": expected melms, sincos or basis, got '" + name + "'");
}

void WriteFeedforwardFile(const FeedforwardDesign& d, const std::string& path,
                          const Provenance& provenance, const std::vector<std::string>& protect) {
  AtomicOutput out(path, protect);
  {
    h5::File f(out.temp_path(), h5::File::Mode::kCreate, path);
    h5::WriteHeader(f, kFeedforwardSchema.name, kFeedforwardSchema.version, provenance);
    f.SetString("method", ToString(d.method));
    f.SetDouble("sample_rate_hz", d.fs);
    f.SetStrings("actuator_names", d.actuator_names);
    f.SetStrings("actuator_units", d.actuator_units);
    f.SetStrings("sensor_names", d.sensor_names);
    f.SetStrings("sensor_units", d.sensor_units);
    f.SetString("model_method", d.model_method);
    if (d.method == FeedforwardMethod::kMeLms) {
      WriteLms(f, d);
    } else {
      WriteClearBox(f, d);
    }
    f.Close();
  }
  out.Commit();
}

FeedforwardDesign ReadFeedforwardFile(const std::string& path) {
  h5::File f(path, h5::File::Mode::kRead);
  h5::CheckSchema(f, kFeedforwardSchema.name, kFeedforwardSchema.version);
  FeedforwardDesign d;
  const std::string method = f.GetString("method");
  try {
    d.method = FeedforwardMethodFromString(method, f.WhereAttr("method"));
  } catch (const Error& e) {
    throw InputError(e.what());
  }
  d.fs = f.GetDouble("sample_rate_hz");
  if (!(d.fs > 0) || !std::isfinite(d.fs)) {
    throw InputError(f.WhereAttr("sample_rate_hz") + " must be a positive number of Hz");
  }
  d.actuator_names = f.GetStrings("actuator_names");
  d.actuator_units = f.GetStrings("actuator_units");
  d.sensor_names = f.GetStrings("sensor_names");
  d.sensor_units = f.GetStrings("sensor_units");
  d.model_method = f.GetString("model_method");
  if (d.method == FeedforwardMethod::kMeLms) {
    ReadLms(f, &d);
  } else {
    ReadClearBox(f, &d);
  }
  d.provenance = h5::ReadProvenance(f);
  return d;
}

std::unique_ptr<FeedforwardController> MakeController(const FeedforwardDesign& d) {
  switch (d.method) {
    case FeedforwardMethod::kMeLms: {
      const Eigen::Index r =
          std::max<Eigen::Index>(1, static_cast<Eigen::Index>(d.reference_names.size()));
      auto c = std::make_unique<MultipleErrorLms>(*d.plant_fir, r, d.lms, d.mu);
      if (d.bound) c->SetStepBound(*d.bound);
      return c;
    }
    case FeedforwardMethod::kSineCosine:
      return std::make_unique<ClearBoxSineCosine>(*d.disturbance_free, d.fs, d.sincos);
    case FeedforwardMethod::kAdaptiveBasis:
      return std::make_unique<ClearBoxAdaptiveBasis>(*d.disturbance_free, d.fs, d.basis);
  }
  throw UsageError("unknown feedforward method");
}

}  // namespace vibiso
