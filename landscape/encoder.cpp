#include "il/landscape/encoder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "il/core/error.h"
#include "il/landscape/vector_field.h"

namespace il::landscape {
namespace {

/// Reusable per-thread state: the cell accumulator and a lazily filled cache of the cells'
/// surface geometry (weight and normal), valid for the sensor being encoded.
struct Scratch {
  explicit Scratch(int res)
      : field(res),
        weight(static_cast<std::size_t>(res) * res * res, -1.f),
        normal(weight.size(), Vec3f::Zero()) {}
  CellField field;
  std::vector<float> weight;  // -1 = not computed yet for this sensor
  std::vector<Vec3f> normal;
  std::vector<int> touched;
};

/// A sample reduced to what the per-sensor pass needs.
struct BinnedSample {
  std::uint32_t frame;
  std::int32_t cell;  // linear cell index in its sensor, x fastest
  Vec3f velocity;
};

/// Histogram sums of a chunk of sensors: [span][attribute][bin], plus per-span counters.
struct Accumulator {
  std::vector<double> hist;
  std::vector<std::uint64_t> activeSensors;
  std::vector<std::uint64_t> samples;
  /// Lowest index of a sensor whose flow gave a non-finite attribute (-1: none). The loops
  /// do not throw; encode() reports it after the reduction.
  std::int32_t overflowSensor = -1;

  Accumulator() = default;
  Accumulator(int spans, int bins)
      : hist(static_cast<std::size_t>(spans) * kAttributeCount * bins, 0.0),
        activeSensors(spans, 0),
        samples(spans, 0) {}
  void add(const Accumulator& o) {
    for (std::size_t i = 0; i < hist.size(); ++i) hist[i] += o.hist[i];
    for (std::size_t i = 0; i < samples.size(); ++i) {
      activeSensors[i] += o.activeSensors[i];
      samples[i] += o.samples[i];
    }
    if (o.overflowSensor >= 0 && (overflowSensor < 0 || o.overflowSensor < overflowSensor)) {
      overflowSensor = o.overflowSensor;
    }
  }
};

/// The error for a sensor whose attributes overflowed: names its fastest sample's particle
/// and time, the likeliest cause (a driver reporting absurd velocities).
RuntimeFailure overflowError(const Recorder& recorder, std::int32_t sensor) {
  const TrajectorySample* fastest = nullptr;
  double fastestSpeed = -1.0;
  for (const TrajectorySample& s : recorder.samples()) {
    if (s.sensor != sensor) continue;
    const double speed = s.velocity.cast<double>().norm();
    if (speed > fastestSpeed) {
      fastestSpeed = speed;
      fastest = &s;
    }
  }
  std::ostringstream msg;
  msg << "encoder: the flow in sensor " << sensor
      << " cannot be represented (an attribute overflows single precision)";
  if (fastest) {
    msg << "; its fastest sample is particle " << fastest->particle
        << " at t = " << recorder.frameTimes()[fastest->frame] << " s moving at " << fastestSpeed
        << " units/s: check the driver's velocities";
  }
  return RuntimeFailure(msg.str());
}

int binOf(float mapped, int bins) {
  return std::min(static_cast<int>(mapped * static_cast<float>(bins)), bins - 1);
}

}  // namespace

void EncoderSettings::validate(const std::string& path) const {
  if (field_resolution < 2 || field_resolution > 32) {
    throw ConfigError(path + "/field_resolution must be in [2, 32] (paper: 4, 8, 16), got " +
                      std::to_string(field_resolution));
  }
  if (bins < 2 || bins > 1024) {
    throw ConfigError(path + "/bins must be in [2, 1024], got " + std::to_string(bins));
  }
  if (time_spans < 1 || time_spans > 1000) {
    throw ConfigError(path + "/time_spans must be in [1, 1000], got " + std::to_string(time_spans));
  }
  for (int i = 0; i < kScaledAttributeCount; ++i) {
    if (!std::isfinite(scales[i]) || scales[i] <= 0.0) {
      throw ConfigError(path + "/scales/" + std::string(attributeName(Attribute(i))) +
                        " must be finite and > 0, got " + std::to_string(scales[i]));
    }
  }
}

float mapAttribute(Attribute a, float value, const EncoderSettings& settings) {
  // In double, so that v + s cannot overflow for any finite float v.
  const double v = value;
  double m;
  if (a == Attribute::Orientation) {
    m = 0.5 * (v + 1.0);
  } else {
    m = v / (v + settings.scales[static_cast<int>(a)]);
  }
  return static_cast<float>(std::clamp(m, 0.0, 1.0));
}

SignatureSettings signatureSettings(const SensorSettings& sensors, const CaptureSettings& capture,
                                    const EncoderSettings& encoder) {
  SignatureSettings s;
  s.field_resolution = encoder.field_resolution;
  s.field_mode = encoder.field_mode;
  s.bins = encoder.bins;
  s.time_spans = encoder.time_spans;
  s.scales = encoder.scales;
  s.sample_distance = sensors.sample_distance;
  s.max_depth = sensors.max_depth;
  s.capture_dt_seconds = capture.dt_seconds;
  return s;
}

EncodeResult encode(const Recorder& recorder, const SurfaceQuery& surface,
                    const EncoderSettings& settings, const SignatureIdentity& identity,
                    bool keepFields, const ProgressFn& progress) {
  settings.validate();
  identity.validate();
  const SensorField& field = recorder.field();
  const std::vector<Sensor>& sensors = field.sensors();
  const std::vector<TrajectorySample>& samples = recorder.samples();
  const std::vector<double>& times = recorder.frameTimes();
  const int spans = settings.time_spans;
  const int bins = settings.bins;
  const int res = settings.field_resolution;

  EncodeResult result;
  Signature& sig = result.signature;
  SensorSettings sensorSettings;
  sensorSettings.sample_distance = field.sampleDistance();
  sensorSettings.max_depth = field.maxDepth();
  sig.settings = signatureSettings(sensorSettings, recorder.capture(), settings);
  sig.scene_name = identity.scene_name;
  sig.scene_hash = identity.scene_hash;
  sig.seed = identity.seed;
  sig.stats.particles = recorder.distinctParticles();
  sig.stats.sensors = sensors.size();
  sig.stats.surface_samples = field.surfaceSamples().size();
  sig.stats.frames = times.size();
  sig.stats.begin_time_seconds = times.empty() ? 0.0 : times.front();

  // Span k holds the frames with time <= t0 + (k+1)/N (t1 - t0); the last one holds all.
  std::vector<std::uint32_t> spanEndFrame(spans, 0);
  sig.spans.resize(spans);
  for (int k = 0; k < spans; ++k) {
    if (times.empty()) continue;
    const double t0 = times.front(), t1 = times.back();
    const double boundary = k == spans - 1 ? std::numeric_limits<double>::infinity()
                                           : t0 + (t1 - t0) * static_cast<double>(k + 1) / spans;
    spanEndFrame[k] = static_cast<std::uint32_t>(
        std::upper_bound(times.begin(), times.end(), boundary) - times.begin());
    sig.spans[k].end_time_seconds = k == spans - 1 ? t1 : boundary;
  }

  // Stable counting sort by sensor into compact records (frame, cell, velocity): within a
  // sensor, samples stay in time order, and the per-sensor pass below reads contiguous
  // memory instead of gathering 40-byte samples from all over the store. Parallel over
  // fixed-size chunks: each chunk counts its sensors, chunk c of sensor s then writes after
  // chunks 0..c-1 of s, so the layout does not depend on the number of threads.
  report(progress, "encode", 0.0);
  constexpr std::size_t kChunk = 1 << 16;
  const std::size_t sensorCount = sensors.size();
  const std::size_t chunks = (samples.size() + kChunk - 1) / kChunk;
  std::vector<std::uint32_t> cursor(chunks * sensorCount, 0);  // [chunk][sensor]
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const auto& r) {
    for (std::size_t c = r.begin(); c < r.end(); ++c) {
      std::uint32_t* count = cursor.data() + c * sensorCount;
      for (std::size_t i = c * kChunk; i < std::min(samples.size(), (c + 1) * kChunk); ++i) {
        ++count[samples[i].sensor];
      }
    }
  });
  std::vector<std::uint32_t> offsets(sensorCount + 1, 0);
  std::vector<std::int32_t> active;
  for (std::size_t s = 0; s < sensorCount; ++s) {
    std::uint32_t running = offsets[s];
    for (std::size_t c = 0; c < chunks; ++c) {
      const std::uint32_t n = cursor[c * sensorCount + s];
      cursor[c * sensorCount + s] = running;
      running += n;
    }
    offsets[s + 1] = running;
    if (running > offsets[s]) active.push_back(static_cast<std::int32_t>(s));
  }
  std::vector<BinnedSample> binned(samples.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const auto& r) {
    for (std::size_t c = r.begin(); c < r.end(); ++c) {
      std::uint32_t* next = cursor.data() + c * sensorCount;
      for (std::size_t i = c * kChunk; i < std::min(samples.size(), (c + 1) * kChunk); ++i) {
        const TrajectorySample& s = samples[i];
        const Sensor& sensor = sensors[s.sensor];
        const Vec3f cellSize = sensor.extent() / static_cast<float>(res);
        Vec3i ijk = ((s.position - sensor.box.min()).cwiseQuotient(cellSize)).cast<int>();
        // The lookup put the sample in this box; clamping only absorbs float rounding at
        // the box's upper faces.
        ijk = ijk.cwiseMax(0).cwiseMin(res - 1);
        binned[next[s.sensor]++] = {s.frame, (ijk.z() * res + ijk.y()) * res + ijk.x(), s.velocity};
      }
    }
  });
  if (keepFields) result.fields.resize(active.size());

  tbb::enumerable_thread_specific<Scratch> scratchPool([res] { return Scratch(res); });

  auto encodeSensor = [&](std::size_t activeIndex, Accumulator& acc) {
    const std::int32_t sensorIndex = active[activeIndex];
    const Sensor& sensor = sensors[sensorIndex];
    Scratch& scratch = scratchPool.local();
    CellField& cells = scratch.field;
    cells.clear();
    for (int c : scratch.touched) scratch.weight[c] = -1.f;
    scratch.touched.clear();

    const float r = sensor.size();
    const Vec3f extent = sensor.extent();
    const Vec3f cellSize = extent / static_cast<float>(res);
    const Vec3f spacing = cellSize / r;  // cell size in ξ = x / r units
    const double volume = static_cast<double>(extent.prod());

    std::uint32_t next = offsets[sensorIndex];
    const std::uint32_t end = offsets[sensorIndex + 1];
    for (int k = 0; k < spans; ++k) {
      for (; next < end && binned[next].frame < spanEndFrame[k]; ++next) {
        cells.add(binned[next].cell, binned[next].velocity);
      }
      acc.samples[k] += next - offsets[sensorIndex];
      if (cells.activeCells().empty()) continue;
      ++acc.activeSensors[k];
      cells.finalize(settings.field_mode);

      const bool keep = keepFields && k == spans - 1;
      SensorCellData* out = keep ? &result.fields[activeIndex] : nullptr;
      if (out) out->sensor = sensorIndex;
      double* hist = acc.hist.data() + static_cast<std::size_t>(k) * kAttributeCount * bins;
      for (int c : cells.activeCells()) {
        if (scratch.weight[c] < 0.f) {
          const int i = c % res, j = (c / res) % res, l = c / (res * res);
          const Vec3f centre =
              sensor.box.min() + cellSize.cwiseProduct(Vec3f(i + 0.5f, j + 0.5f, l + 0.5f));
          const SurfacePoint sp = surface.closest(centre);
          const float q = sp.distance / r;
          scratch.weight[c] = std::exp(-q * q);
          scratch.normal[c] = sp.normal;
          scratch.touched.push_back(c);
        }
        const Vec3f& u = cells.vector(c);
        const FlowAttributes fa = flowAttributes(cells.gradient(c, spacing));
        const float speed = u.norm();
        const float orientation = speed > 0.f ? u.dot(scratch.normal[c]) / speed : 0.f;
        const std::array<float, kAttributeCount> values{fa.tensor,    fa.dilatation, fa.shear,
                                                        fa.vorticity, speed,         orientation};
        if (!std::all_of(values.begin(), values.end(), [](float v) { return std::isfinite(v); })) {
          if (acc.overflowSensor < 0) acc.overflowSensor = sensorIndex;
          continue;
        }
        const double w = volume * static_cast<double>(scratch.weight[c]);
        for (int a = 0; a < kAttributeCount; ++a) {
          const float m = mapAttribute(static_cast<Attribute>(a), values[a], settings);
          hist[a * bins + binOf(m, bins)] += w;
        }
        if (out) {
          out->cells.push_back(c);
          out->vectors.push_back(u);
          out->counts.push_back(cells.count(c));
          out->attributes.push_back(values);
          out->weights.push_back(scratch.weight[c]);
        }
      }
    }
  };

  // Deterministic reduce: the split pattern is fixed by the grain size, not by the threads,
  // and each chunk sums its sensors in index order.
  const Accumulator total = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, active.size(), 8), Accumulator(spans, bins),
      [&](const tbb::blocked_range<std::size_t>& range, Accumulator acc) {
        for (std::size_t i = range.begin(); i < range.end(); ++i) encodeSensor(i, acc);
        return acc;
      },
      [](Accumulator a, const Accumulator& b) {
        a.add(b);
        return a;
      });

  if (total.overflowSensor >= 0) throw overflowError(recorder, total.overflowSensor);

  for (int k = 0; k < spans; ++k) {
    SpanHistograms& span = sig.spans[k];
    span.active_sensors = total.activeSensors[k];
    span.samples = total.samples[k];
    for (int a = 0; a < kAttributeCount; ++a) {
      const double* h =
          total.hist.data() + (static_cast<std::size_t>(k) * kAttributeCount + a) * bins;
      double sum = 0.0;
      for (int b = 0; b < bins; ++b) sum += h[b];
      span.histograms[a].assign(bins, 0.0);
      if (sum > 0.0) {
        for (int b = 0; b < bins; ++b) span.histograms[a][b] = h[b] / sum;
      }
    }
  }
  report(progress, "encode", 1.0);
  return result;
}

}  // namespace il::landscape
