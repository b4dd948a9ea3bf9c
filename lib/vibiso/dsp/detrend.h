// Detrending: removing a per-channel offset, or offset and linear drift, before identification.
//
//   none    x'(k) = x(k)
//   mean    x'(k) = x(k) - a_c                       a_c = mean of channel c over the fit range
//   linear  x'(k) = x(k) - a_c - b_c t_k,  t_k = k / fs (s)   a_c, b_c by least squares there
//
// The trend is fitted on a sample range (the estimation part of a record) and expressed with its
// time origin at sample 0 of the record, so removing it from the whole record (estimation and
// validation parts alike) treats every sample the same, and a later stage can remove the same
// trend from the raw log (the model file stores a_c and b_c; docs/hdf5-schema.md).
// Units: a_c in the channel's unit, b_c in the channel's unit per second.
#pragma once

#include <Eigen/Core>
#include <string>

#include "vibiso/core/fields.h"

namespace vibiso {

enum class DetrendKind { kNone, kMean, kLinear };

// "none", "mean", "linear".
std::string ToString(DetrendKind kind);
template <>
struct EnumCount<DetrendKind> : std::integral_constant<int, 3> {};
// Inverse of ToString; UsageError naming `option` and the accepted names otherwise.
DetrendKind DetrendKindFromString(const std::string& name, const std::string& option);

struct Trend {
  DetrendKind kind = DetrendKind::kNone;
  Eigen::VectorXd offset;       // a_c per channel, the trend's value at sample 0
  Eigen::VectorXd slope_per_s;  // b_c per channel (0 unless linear)
};

// Fits the trend of `kind` to rows first .. first + count - 1 of x (N x c) at sample rate fs > 0.
// count >= 1 for mean, >= 2 for linear (UsageError otherwise, as for a range outside x).
Trend FitTrend(const Eigen::Ref<const Eigen::MatrixXd>& x, DetrendKind kind, double fs,
               Eigen::Index first, Eigen::Index count);

// x(k, c) -= offset(c) + slope_per_s(c) (k + first_sample) / fs for every row k of x, where x
// starts at record sample first_sample. A kNone trend (or one without channels) leaves x as is;
// otherwise the trend must have x.cols() channels (UsageError).
void RemoveTrend(const Trend& trend, double fs, Eigen::Index first_sample,
                 Eigen::Ref<Eigen::MatrixXd> x);

}  // namespace vibiso
