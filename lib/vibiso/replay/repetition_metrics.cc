#include "vibiso/replay/repetition_metrics.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "vibiso/control/batch/learning_gain.h"
#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/dsp/tone_phasor.h"

namespace vibiso {

namespace {

using Eigen::Index;

constexpr double kRepetitionNaN = std::numeric_limits<double>::quiet_NaN();

// JSON has no infinity or NaN: those are null.
nlohmann::json RepetitionJson(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

nlohmann::json VectorJson(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Index i = 0; i < v.size(); ++i) a.push_back(RepetitionJson(v(i)));
  return a;
}

// Row by row: one array per repetition.
nlohmann::json MatrixJson(const Eigen::MatrixXd& m) {
  nlohmann::json a = nlohmann::json::array();
  for (Index r = 0; r < m.rows(); ++r) a.push_back(VectorJson(m.row(r).transpose()));
  return a;
}

// The checks both entry points share; returns the number of whole repetitions.
int CheckRecord(const Eigen::Ref<const Eigen::MatrixXd>& y, double fs, int repetition_samples,
                const std::string& what) {
  if (!(fs > 0.0) || !std::isfinite(fs)) {
    throw UsageError(what + ": fs: expected a sample rate > 0 Hz, got " + ShortNumber(fs));
  }
  if (repetition_samples < 1) {
    throw UsageError(what + ": repetition_samples: expected R >= 1, got " +
                     std::to_string(repetition_samples));
  }
  if (y.cols() < 1) throw InputError(what + ": y has no sensor columns");
  if (y.rows() < repetition_samples) {
    throw UsageError(
        what + ": the record holds " + std::to_string(y.rows()) +
        " samples, fewer than one whole repetition of R = " + std::to_string(repetition_samples));
  }
  if (!y.allFinite()) throw InputError(what + ": y has non-finite samples");
  return static_cast<int>(y.rows() / repetition_samples);
}

double BlockRms(const Eigen::Ref<const Eigen::MatrixXd>& x, Index start, Index rows) {
  return std::sqrt(x.middleRows(start, rows).squaredNorm() / static_cast<double>(rows));
}

// exp of the least-squares slope of ln v(r) against r over r = first .. last; NaN with fewer
// than 3 points.
double FittedFactor(const Eigen::Ref<const Eigen::VectorXd>& v, int first, int last) {
  const int n = last - first + 1;
  if (n < 3) return kRepetitionNaN;
  double mean_r = 0.0, mean_l = 0.0;
  for (int r = first; r <= last; ++r) {
    mean_r += r;
    mean_l += std::log(v(r));
  }
  mean_r /= n;
  mean_l /= n;
  double srl = 0.0, srr = 0.0;
  for (int r = first; r <= last; ++r) {
    srl += (r - mean_r) * (std::log(v(r)) - mean_l);
    srr += (r - mean_r) * (r - mean_r);
  }
  return std::exp(srl / srr);
}

double RepetitionsTo20Db(double contraction) {
  if (!(contraction >= 0.0)) return kRepetitionNaN;  // NaN: not measured
  return RepetitionsToReach(contraction, -20.0);
}

}  // namespace

nlohmann::json RepetitionMetrics::ToJson() const {
  nlohmann::json j;
  j["fs"] = RepetitionJson(fs);
  j["repetition_samples"] = repetition_samples;
  j["repetitions"] = repetitions;
  j["time_s"] = VectorJson(time_s);
  j["error_rms"] = VectorJson(error_rms);
  j["uncontrolled_rms"] = VectorJson(uncontrolled_rms);
  j["frequencies_hz"] = frequencies_hz;
  j["tone_residual"] = MatrixJson(tone_residual);
  j["tone_uncontrolled"] = MatrixJson(tone_uncontrolled);
  j["final_tone_attenuation_db"] = VectorJson(final_tone_attenuation_db);
  j["repetitions_to_20db"] = repetitions_to_20db;
  return j;
}

RepetitionMetrics ComputeRepetitionMetrics(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                           const Eigen::Ref<const Eigen::MatrixXd>& y0, double fs,
                                           int repetition_samples,
                                           const std::vector<double>& frequencies_hz) {
  const std::string what = "repetition metrics";
  const int reps = CheckRecord(y, fs, repetition_samples, what);
  if (y0.rows() != y.rows() || y0.cols() != y.cols()) {
    throw InputError(what + ": y is " + ShapeText(y.rows(), y.cols()) + " but y0 is " +
                     ShapeText(y0.rows(), y0.cols()) + " (expected the same samples x sensors)");
  }
  if (!y0.allFinite()) throw InputError(what + ": y0 has non-finite samples");
  const Index R = repetition_samples;
  const Index f = static_cast<Index>(frequencies_hz.size());

  RepetitionMetrics m;
  m.fs = fs;
  m.repetition_samples = repetition_samples;
  m.repetitions = reps;
  m.frequencies_hz = frequencies_hz;
  m.time_s.resize(reps);
  m.error_rms.resize(reps);
  m.uncontrolled_rms.resize(reps);
  m.tone_residual.resize(reps, f);
  m.tone_uncontrolled.resize(reps, f);
  for (int r = 0; r < reps; ++r) {
    m.time_s(r) = static_cast<double>(r * R) / fs;
    m.error_rms(r) = BlockRms(y, r * R, R);
    m.uncontrolled_rms(r) = BlockRms(y0, r * R, R);
  }
  if (f > 0) {
    TonePhasorEstimator estimator(frequencies_hz, fs, repetition_samples,
                                  static_cast<int>(y.cols()));
    Eigen::MatrixXcd phasors(f, y.cols());
    for (int r = 0; r < reps; ++r) {
      estimator.Estimate(y.middleRows(r * R, R), r * R, phasors);
      m.tone_residual.row(r) = phasors.rowwise().norm().transpose();
      estimator.Estimate(y0.middleRows(r * R, R), r * R, phasors);
      m.tone_uncontrolled.row(r) = phasors.rowwise().norm().transpose();
    }
  }
  m.final_tone_attenuation_db.resize(f);
  for (Index i = 0; i < f; ++i) {
    m.final_tone_attenuation_db(i) =
        20.0 * std::log10(m.tone_uncontrolled(reps - 1, i) / m.tone_residual(reps - 1, i));
  }
  const double target = 0.1 * m.uncontrolled_rms(0);
  for (int r = reps - 1; r >= 0 && m.error_rms(r) <= target; --r) m.repetitions_to_20db = r;
  return m;
}

nlohmann::json DirectionDecay::ToJson() const {
  nlohmann::json j;
  j["frequency_hz"] = RepetitionJson(frequency_hz);
  j["magnitude"] = MatrixJson(magnitude);
  j["predicted_contraction"] = VectorJson(predicted_contraction);
  j["measured_contraction"] = VectorJson(measured_contraction);
  j["predicted_repetitions_to_20db"] = VectorJson(predicted_repetitions_to_20db);
  j["measured_repetitions_to_20db"] = VectorJson(measured_repetitions_to_20db);
  j["observed_repetitions_to_20db"] = VectorJson(observed_repetitions_to_20db);
  j["plant_eigenvalues"] = VectorJson(plant_eigenvalues);
  return j;
}

DirectionDecay MeasureDirectionDecay(const Eigen::Ref<const Eigen::MatrixXd>& y, double fs,
                                     int repetition_samples, const DirectionPrediction& prediction,
                                     int skip, double floor) {
  const std::string what = "direction decay";
  const int reps = CheckRecord(y, fs, repetition_samples, what);
  const Index q = y.cols();
  if (prediction.coordinates.rows() != q || prediction.coordinates.cols() != q) {
    throw InputError(what + ": prediction.coordinates is " +
                     ShapeText(prediction.coordinates.rows(), prediction.coordinates.cols()) +
                     ", expected " + ShapeText(q, q) + " for the record's " + std::to_string(q) +
                     " sensors");
  }
  if (prediction.contraction.size() != q) {
    throw InputError(what + ": prediction.contraction has " +
                     std::to_string(prediction.contraction.size()) + " entries, expected " +
                     std::to_string(q));
  }
  if (prediction.plant_eigenvalues.size() != 0 && prediction.plant_eigenvalues.size() != q) {
    throw InputError(what + ": prediction.plant_eigenvalues has " +
                     std::to_string(prediction.plant_eigenvalues.size()) +
                     " entries, expected 0 or " + std::to_string(q));
  }
  if (skip < 0) throw UsageError(what + ": skip: expected >= 0, got " + std::to_string(skip));
  if (!(floor >= 0.0) || !std::isfinite(floor)) {
    throw UsageError(what + ": floor: expected a finite value >= 0, got " + ShortNumber(floor));
  }
  const Index R = repetition_samples;

  DirectionDecay d;
  d.frequency_hz = prediction.frequency_hz;
  d.predicted_contraction = prediction.contraction;
  d.plant_eigenvalues = prediction.plant_eigenvalues;
  d.magnitude.resize(reps, q);
  TonePhasorEstimator estimator({prediction.frequency_hz}, fs, repetition_samples,
                                static_cast<int>(q));
  Eigen::MatrixXcd phasor(1, q);
  for (int r = 0; r < reps; ++r) {
    estimator.Estimate(y.middleRows(r * R, R), r * R, phasor);
    d.magnitude.row(r) =
        (prediction.coordinates * phasor.row(0).transpose()).cwiseAbs().transpose();
  }
  d.measured_contraction.resize(q);
  d.predicted_repetitions_to_20db.resize(q);
  d.measured_repetitions_to_20db.resize(q);
  d.observed_repetitions_to_20db.resize(q);
  for (Index i = 0; i < q; ++i) {
    // The fit ends before the first repetition at or below the floor: beyond it the magnitude is
    // the noise's, which would bias the factor towards 1.
    int last = skip - 1;
    while (last + 1 < reps && d.magnitude(last + 1, i) > floor) ++last;
    d.measured_contraction(i) = FittedFactor(d.magnitude.col(i), skip, last);
    d.predicted_repetitions_to_20db(i) = RepetitionsTo20Db(d.predicted_contraction(i));
    d.measured_repetitions_to_20db(i) = RepetitionsTo20Db(d.measured_contraction(i));
    d.observed_repetitions_to_20db(i) = kRepetitionNaN;
    for (int r = 0; r < reps; ++r) {
      if (d.magnitude(r, i) <= 0.1 * d.magnitude(0, i)) {
        d.observed_repetitions_to_20db(i) = r;
        break;
      }
    }
  }
  return d;
}

}  // namespace vibiso
