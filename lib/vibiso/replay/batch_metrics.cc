#include "vibiso/replay/batch_metrics.h"

namespace vibiso {

BatchMetrics ComputeBatchMetrics(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                 const Eigen::Ref<const Eigen::MatrixXd>& y0,
                                 const Eigen::Ref<const Eigen::MatrixXd>& noise, double fs,
                                 Eigen::Index repetition_samples,
                                 const std::vector<DirectionPrediction>& predictions) {
  BatchMetrics b;
  const Eigen::Index R = repetition_samples;
  if (!(R > 0 && y.rows() >= R)) return b;
  const int r = static_cast<int>(R);
  std::vector<double> freqs;
  for (const auto& p : predictions) freqs.push_back(p.frequency_hz);
  b.repetitions = ComputeRepetitionMetrics(y, y0, fs, r, freqs);
  for (const DirectionPrediction& dp : predictions) {
    double floor = 0.0;
    if (noise.rows() == y.rows()) {
      const DirectionDecay n = MeasureDirectionDecay(noise, fs, r, dp, 0);
      floor = kNoiseFloorFactor * n.magnitude.colwise().mean().maxCoeff();
    }
    b.directions.push_back(MeasureDirectionDecay(y, fs, r, dp, 1, floor));
  }
  return b;
}

}  // namespace vibiso
