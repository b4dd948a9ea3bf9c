#include "vibiso/dsp/channel_stats.h"

#include <algorithm>
#include <cmath>

#include "vibiso/core/format.h"

namespace vibiso {
ChannelStatsAccumulator::ChannelStatsAccumulator(Eigen::Index channels)
    : channels_(static_cast<size_t>(channels)) {}

void ChannelStatsAccumulator::Add(const Eigen::Ref<const Eigen::MatrixXd>& block) {
  for (Eigen::Index c = 0; c < block.cols() && c < static_cast<Eigen::Index>(channels_.size());
       ++c) {
    Channel& ch = channels_[static_cast<size_t>(c)];
    for (Eigen::Index r = 0; r < block.rows(); ++r) {
      const double x = block(r, c);
      if (!std::isfinite(x)) continue;
      const double k = static_cast<double>(k_ + r);
      if (ch.n == 0) {
        ch.x0 = ch.min = ch.max = x;
      }
      ++ch.n;
      const double d = x - ch.x0;
      ch.s1 += d;
      ch.s2 += d * d;
      ch.sk += k;
      ch.skk += k * k;
      ch.skx += k * d;
      // Runs at the running extremes: a new extreme restarts the count, a run that ends at the
      // extreme is kept when long enough. At the end the running extremes are the extremes.
      if (x > ch.max) {
        ch.max = x;
        ch.run_max = 0;
        ch.clipped_max = 0;
      }
      if (x < ch.min) {
        ch.min = x;
        ch.run_min = 0;
        ch.clipped_min = 0;
      }
      auto step = [x](double extreme, Eigen::Index* run, Eigen::Index* clipped) {
        if (x == extreme) {
          ++*run;
          return;
        }
        if (*run >= kClipRun) *clipped += *run;
        *run = 0;
      };
      step(ch.max, &ch.run_max, &ch.clipped_max);
      step(ch.min, &ch.run_min, &ch.clipped_min);
      if (static_cast<Eigen::Index>(ch.levels.size()) <= kLevelSignal &&
          std::find(ch.levels.begin(), ch.levels.end(), x) == ch.levels.end()) {
        ch.levels.push_back(x);
      }
    }
  }
  k_ += block.rows();
}

std::vector<ChannelStats> ChannelStatsAccumulator::Finish() const {
  std::vector<ChannelStats> out(channels_.size());
  for (size_t c = 0; c < channels_.size(); ++c) {
    const Channel& ch = channels_[c];
    ChannelStats& s = out[c];
    if (ch.n == 0) continue;
    s.samples = ch.n;
    const double n = static_cast<double>(ch.n);
    const double m1 = ch.s1 / n;
    s.mean = ch.x0 + m1;
    s.min = ch.min;
    s.max = ch.max;
    const double var = std::max(0.0, ch.s2 / n - m1 * m1);
    s.std = std::sqrt(var);
    // Least-squares line in the sample index k: slope = cov(k, x) / var(k).
    const double kbar = ch.sk / n;
    const double var_k = ch.skk / n - kbar * kbar;
    if (ch.n >= 2 && var_k > 0.0) {
      const double cov = ch.skx / n - kbar * m1;
      const double slope = cov / var_k;  // per sample
      s.drift = slope * (n - 1.0);
      s.residual_std = std::sqrt(std::max(0.0, var - slope * cov));
    } else {
      s.residual_std = s.std;
    }
    s.levels_signal = static_cast<Eigen::Index>(ch.levels.size()) <= kLevelSignal;
    if (s.max > s.min && !s.levels_signal) {
      const auto finished = [](Eigen::Index run, Eigen::Index clipped) {
        return clipped + (run >= kClipRun ? run : 0);
      };
      s.clipped = finished(ch.run_max, ch.clipped_max) + finished(ch.run_min, ch.clipped_min);
    }
  }
  return out;
}

std::vector<ChannelStats> ComputeChannelStats(const Eigen::Ref<const Eigen::MatrixXd>& x) {
  ChannelStatsAccumulator a(x.cols());
  a.Add(x);
  return a.Finish();
}

std::vector<std::string> DataQualityNotes(const std::vector<std::string>& names,
                                          const std::vector<std::string>& units,
                                          const std::vector<ChannelStats>& stats,
                                          const std::string& offset_hint,
                                          const std::string& drift_hint) {
  std::vector<std::string> notes;
  for (size_t c = 0; c < stats.size() && c < names.size(); ++c) {
    const ChannelStats& s = stats[c];
    const std::string& name = names[c];
    const std::string unit = c < units.size() && !units[c].empty() ? " " + units[c] : std::string();
    if (!(s.std > 0.0)) {
      notes.push_back(name + ": constant at " + ShortNumber(s.mean) + unit +
                      " (no variation: it carries no information for identification)");
      continue;
    }
    if (std::abs(s.mean) > kOffsetRatio * s.std) {
      notes.push_back(name + ": offset " + ShortNumber(s.mean) + unit + " is " +
                      ShortNumber(std::abs(s.mean) / s.std, 3) + " x its standard deviation " +
                      ShortNumber(s.std) + unit + offset_hint);
    }
    if (s.residual_std > 0.0 && std::abs(s.drift) > kDriftRatio * s.residual_std) {
      notes.push_back(name + ": drifts by " + ShortNumber(s.drift) + unit + " over the record, " +
                      ShortNumber(std::abs(s.drift) / s.residual_std, 3) +
                      " x its variation about the trend" + drift_hint);
    }
    if (s.clipped > 0) {
      const double pct = 100.0 * static_cast<double>(s.clipped) /
                         static_cast<double>(std::max<Eigen::Index>(s.samples, 1));
      notes.push_back(
          name + ": " + std::to_string(s.clipped) + " samples (" + ShortNumber(pct, 3) +
          " %) in runs of " + std::to_string(kClipRun) + " or more at its extreme values " +
          ShortNumber(s.min) + " / " + ShortNumber(s.max) + unit +
          ": clipped? exclude those parts (identify --estimate) or re-record with more range");
    }
  }
  return notes;
}

}  // namespace vibiso
