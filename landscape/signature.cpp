#include "il/landscape/signature.h"

#include <cmath>
#include <sstream>

#include "il/core/error.h"

namespace il::landscape {
namespace {

constexpr std::array<std::string_view, kAttributeCount> kAttributeNames{
    "tensor_magnitude", "dilatation",       "shear_strain_rate",
    "vorticity",        "vector_magnitude", "orientation"};

template <typename T>
void requireEqual(std::string_view setting, const T& a, const T& b) {
  if (a == b) return;
  std::ostringstream msg;
  msg.precision(17);
  msg << "signatures are not comparable: " << setting << " differs (" << a << " vs " << b << ")";
  throw IncompatibleError(msg.str());
}

}  // namespace

std::string_view attributeName(Attribute a) {
  return kAttributeNames[static_cast<int>(a)];
}

Attribute attributeFromName(std::string_view name) {
  for (int i = 0; i < kAttributeCount; ++i) {
    if (kAttributeNames[i] == name) return static_cast<Attribute>(i);
  }
  std::string valid;
  for (auto n : kAttributeNames) valid += (valid.empty() ? "" : ", ") + std::string(n);
  throw ConfigError("unknown attribute '" + std::string(name) + "' (valid: " + valid + ")");
}

std::string_view fieldModeName(FieldMode m) {
  return m == FieldMode::TimeVariant ? "time_variant" : "normalized";
}

FieldMode fieldModeFromName(std::string_view name) {
  if (name == "time_variant") return FieldMode::TimeVariant;
  if (name == "normalized") return FieldMode::Normalized;
  throw ConfigError("unknown field mode '" + std::string(name) +
                    "' (valid: time_variant, normalized)");
}

void SignatureIdentity::validate() const {
  if (scene_name.empty()) {
    throw ConfigError("signature identity: scene_name must not be empty (name the scene or run)");
  }
}

void AttributeWeights::validate(const std::string& path) const {
  double sum = 0.0;
  for (int i = 0; i < kAttributeCount; ++i) {
    if (!std::isfinite(w[i]) || w[i] < 0.0) {
      throw ConfigError(path + "/" + std::string(kAttributeNames[i]) +
                        " must be finite and >= 0, got " + std::to_string(w[i]));
    }
    sum += w[i];
  }
  if (sum <= 0.0) throw ConfigError(path + ": at least one weight must be > 0");
}

namespace {

/// Throws DataError unless every histogram of `span` has `bins` finite values >= 0 that sum
/// to 1 (to 1e-9), or to 0, and to 0 where the span saw no sensor. `where()` names the span
/// in messages (built only on failure: distance matrices call this n^2 times).
template <typename Where>
void validateSpan(const SpanHistograms& span, int bins, const Where& where) {
  for (int a = 0; a < kAttributeCount; ++a) {
    const std::vector<double>& h = span.histograms[a];
    const auto path = [&] { return where() + "/histograms/" + std::string(kAttributeNames[a]); };
    if (h.size() != static_cast<std::size_t>(bins)) {
      throw DataError(path() + " has " + std::to_string(h.size()) + " bins, settings.bins says " +
                      std::to_string(bins));
    }
    double sum = 0.0;
    for (std::size_t b = 0; b < h.size(); ++b) {
      if (!std::isfinite(h[b]) || h[b] < 0.0) {
        std::ostringstream msg;
        msg << path() << "/" << b << " is " << h[b] << "; histogram values are finite and >= 0";
        throw DataError(msg.str());
      }
      sum += h[b];
    }
    if (sum != 0.0 && std::abs(sum - 1.0) > 1e-9) {
      std::ostringstream msg;
      msg.precision(17);
      msg << path() << " sums to " << sum << ", not 1 (or 0 for a span that saw nothing)";
      throw DataError(msg.str());
    }
    if (sum != 0.0 && span.active_sensors == 0) {
      throw DataError(path() + " is not empty, but the span saw no sensor (active_sensors 0)");
    }
  }
}

}  // namespace

Signature mergeBins(const Signature& sig, int factor) {
  if (factor < 1 || sig.settings.bins % factor != 0) {
    throw ConfigError("merge bins: " + std::to_string(factor) + " does not divide the " +
                      std::to_string(sig.settings.bins) + " bins of the signature");
  }
  if (factor == 1) return sig;
  Signature out = sig;
  out.settings.bins = sig.settings.bins / factor;
  for (SpanHistograms& span : out.spans) {
    for (std::vector<double>& h : span.histograms) {
      if (h.empty()) continue;
      std::vector<double> coarse(h.size() / std::size_t(factor), 0.0);
      for (std::size_t b = 0; b < h.size(); ++b) coarse[b / std::size_t(factor)] += h[b];
      h = std::move(coarse);
    }
  }
  return out;
}

void validateSignature(const Signature& sig, const std::string& source) {
  const SignatureSettings& s = sig.settings;
  if (s.bins < 1 || s.time_spans < 1) {
    throw DataError(source + ": settings.bins and settings.time_spans must be >= 1");
  }
  if (sig.spans.size() != static_cast<std::size_t>(s.time_spans)) {
    throw DataError(source + ": holds " + std::to_string(sig.spans.size()) +
                    " spans, settings.time_spans says " + std::to_string(s.time_spans));
  }
  for (std::size_t k = 0; k < sig.spans.size(); ++k) {
    validateSpan(sig.spans[k], s.bins, [&] { return source + ": /spans/" + std::to_string(k); });
  }
}

void checkComparable(const Signature& a, const Signature& b) {
  requireEqual("format_version", a.format_version, b.format_version);
  const SignatureSettings& x = a.settings;
  const SignatureSettings& y = b.settings;
  requireEqual("field_resolution", x.field_resolution, y.field_resolution);
  requireEqual("field_mode", fieldModeName(x.field_mode), fieldModeName(y.field_mode));
  requireEqual("bins", x.bins, y.bins);
  requireEqual("time_spans", x.time_spans, y.time_spans);
  for (int i = 0; i < kScaledAttributeCount; ++i) {
    requireEqual("scales." + std::string(kAttributeNames[i]), x.scales[i], y.scales[i]);
  }
  requireEqual("sample_distance", x.sample_distance, y.sample_distance);
  requireEqual("max_depth", x.max_depth, y.max_depth);
  requireEqual("capture_dt_seconds", x.capture_dt_seconds, y.capture_dt_seconds);
  requireEqual("span count", a.spans.size(), b.spans.size());
}

double bhattacharyyaDistance(const std::vector<double>& p, const std::vector<double>& q) {
  double sp = 0.0, sq = 0.0, bc = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    sp += p[k];
    sq += q[k];
    bc += std::sqrt(p[k] * q[k]);
  }
  if (sp == 0.0 || sq == 0.0) return (sp == 0.0 && sq == 0.0) ? 0.0 : 1.0;
  // Histograms are stored with unit sum; dividing again guards against rounding so that
  // the coefficient never exceeds 1 and d(a, a) is exactly 0.
  bc /= std::sqrt(sp * sq);
  return std::sqrt(std::max(0.0, 1.0 - bc));
}

double distance(const Signature& a, const Signature& b, const AttributeWeights& weights, int span) {
  checkComparable(a, b);
  weights.validate();
  const int spans = static_cast<int>(a.spans.size());
  if (spans == 0) throw ConfigError("signature holds no spans");
  if (span < -1 || span >= spans) {
    throw ConfigError("span " + std::to_string(span) + " out of range [0, " +
                      std::to_string(spans - 1) + "]");
  }
  const SpanHistograms& ha = span < 0 ? a.full() : a.spans[span];
  const SpanHistograms& hb = span < 0 ? b.full() : b.spans[span];
  // Only the compared spans: distance matrices call this n^2 times.
  const int k = span < 0 ? spans - 1 : span;
  for (const Signature* s : {&a, &b}) {
    validateSpan(s == &a ? ha : hb, s->settings.bins,
                 [&] { return "signature '" + s->scene_name + "': /spans/" + std::to_string(k); });
  }
  double sum = 0.0;
  for (int i = 0; i < kAttributeCount; ++i) {
    sum += weights.w[i] * bhattacharyyaDistance(ha.histograms[i], hb.histograms[i]);
  }
  return sum / kAttributeCount;
}

}  // namespace il::landscape
