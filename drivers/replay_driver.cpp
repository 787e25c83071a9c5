#include "il/drivers/replay_driver.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "il/core/error.h"

namespace il::drivers {

namespace {

const ReplaySettings& validated(const ReplaySettings& settings) {
  settings.validate("driver");
  return settings;
}

/// Reorders `values` so that values[i] becomes values[order[i]].
template <class T>
void permute(std::vector<T>& values, const std::vector<std::size_t>& order) {
  std::vector<T> sorted(values.size());
  for (std::size_t i = 0; i < order.size(); ++i) sorted[i] = values[order[i]];
  values.swap(sorted);
}

}  // namespace

void ReplaySettings::validate(const std::string& path) const {
  if (!std::isfinite(time_offset_seconds)) {
    throw ConfigError(path + "/time_offset_seconds must be finite, got " +
                      std::to_string(time_offset_seconds));
  }
  if (!std::isfinite(time_tolerance_seconds) || time_tolerance_seconds < 0.0) {
    throw ConfigError(path + "/time_tolerance_seconds must be finite and >= 0, got " +
                      std::to_string(time_tolerance_seconds));
  }
}

ReplayDriver::ReplayDriver(std::filesystem::path file, ReplaySettings settings)
    : settings_(validated(settings)), reader_(file) {
  moveTo(fileTimeSeconds());
}

bool ReplayDriver::finished() const {
  if (haveLater_) return false;
  return !haveEarlier_ ||
         fileTimeSeconds() >= earlier_.time_seconds - settings_.time_tolerance_seconds;
}

void ReplayDriver::onAdvance(double dtSeconds) {
  const double target = fileTimeSeconds() + dtSeconds;
  try {
    moveTo(target);
  } catch (const IoError& e) {
    // The contract asks a driver that cannot go on to say so as a RuntimeFailure with the
    // time; the reader's message already names the file, frame and byte offset.
    throw RuntimeFailure("replay driver at file time " + std::to_string(target) +
                         " s: " + e.what());
  }
}

bool ReplayDriver::readSorted(TrajectoryFrame& frame) {
  if (!reader_.next(frame)) return false;
  const auto& ids = frame.ids;
  if (!std::is_sorted(ids.begin(), ids.end())) {
    // Sorting once on load lets every interpolation match ids by a linear merge.
    order_.resize(ids.size());
    std::iota(order_.begin(), order_.end(), std::size_t{0});
    std::sort(order_.begin(), order_.end(),
              [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
    permute(frame.ids, order_);
    permute(frame.positions, order_);
    permute(frame.velocities, order_);
  }
  return true;
}

void ReplayDriver::moveTo(double fileTime) {
  const double tol = settings_.time_tolerance_seconds;
  // Polling here, also after an earlier end of data, is what lets playback follow a file
  // that another process is still writing.
  if (!haveLater_) haveLater_ = readSorted(later_);
  while (haveLater_ && later_.time_seconds <= fileTime + tol) {
    // Swapping recycles the old earlier frame's buffers for the next read.
    std::swap(earlier_, later_);
    haveEarlier_ = true;
    haveLater_ = false;  // stays false if the read throws: later_ holds stale data
    haveLater_ = readSorted(later_);
  }

  if (!haveEarlier_) {
    view_ = {};
    return;
  }
  if (fileTime <= earlier_.time_seconds + tol) {
    view_ = earlier_.view();
    return;
  }
  if (!haveLater_) {
    view_ = {};
    return;
  }

  // Strictly between two frames: particles present in both, matched by a merge of the
  // id-sorted frames, then interpolated in parallel.
  matchEarlier_.clear();
  matchLater_.clear();
  std::size_t a = 0, b = 0;
  while (a < earlier_.ids.size() && b < later_.ids.size()) {
    if (earlier_.ids[a] < later_.ids[b]) {
      ++a;
    } else if (later_.ids[b] < earlier_.ids[a]) {
      ++b;
    } else {
      matchEarlier_.push_back(a++);
      matchLater_.push_back(b++);
    }
  }
  const std::size_t n = matchEarlier_.size();
  ids_.resize(n);
  positions_.resize(n);
  velocities_.resize(n);
  const double w =
      (fileTime - earlier_.time_seconds) / (later_.time_seconds - earlier_.time_seconds);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        const std::size_t ia = matchEarlier_[i], ib = matchLater_[i];
                        ids_[i] = earlier_.ids[ia];
                        positions_[i] = ((1.0 - w) * earlier_.positions[ia].cast<double>() +
                                         w * later_.positions[ib].cast<double>())
                                            .cast<float>();
                        velocities_[i] = ((1.0 - w) * earlier_.velocities[ia].cast<double>() +
                                          w * later_.velocities[ib].cast<double>())
                                             .cast<float>();
                      }
                    });
  view_ = {ids_, positions_, velocities_};
}

}  // namespace il::drivers
