#pragma once
/// @file
/// @brief The interaction signature (global attribute histograms) and its distance.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace il::landscape {

/// The six attributes of the paper's Appendix, in signature order.
enum class Attribute : int {
  TensorMagnitude = 0,  ///< M_t = sqrt(1/2 Σ T_ij^2)
  Dilatation,           ///< M_d = sqrt(Σ ε_i^2)
  ShearStrainRate,      ///< M_s = sqrt(Σ θ_i^2)
  Vorticity,            ///< M_ω = sqrt(Σ ω_i^2) (the paper prints θ here: a typo)
  VectorMagnitude,      ///< |u|
  Orientation,          ///< dot(u/|u|, closest surface normal)
};
inline constexpr int kAttributeCount = 6;
/// Attributes with a reference scale (all but orientation, whose range is fixed).
inline constexpr int kScaledAttributeCount = 5;

/// Snake-case name used in files, e.g. "shear_strain_rate".
std::string_view attributeName(Attribute a);
/// @throw ConfigError for an unknown name (lists the valid ones).
Attribute attributeFromName(std::string_view name);

/// How a cell's vector is normalised (paper, "Time variance").
enum class FieldMode {
  TimeVariant,  ///< F = sample count: the mean velocity, keeps speed
  Normalized,   ///< F = |Σ u|: unit direction only
};
std::string_view fieldModeName(FieldMode m);
/// @throw ConfigError for an unknown name.
FieldMode fieldModeFromName(std::string_view name);

/// Everything that decides whether two signatures can be compared. Two signatures whose
/// settings differ in any field are not comparable (see checkComparable).
struct SignatureSettings {
  int field_resolution = 8;
  FieldMode field_mode = FieldMode::TimeVariant;
  int bins = 16;
  int time_spans = 8;
  /// Reference scale s per scaled attribute; a value v maps to v / (v + s).
  std::array<double, kScaledAttributeCount> scales{1.0, 1.0, 1.0, 1.0, 1.0};
  double sample_distance = 0.1;
  int max_depth = 8;
  double capture_dt_seconds = 0.025;
};

/// The global histograms of one time prefix [t_begin, end_time].
struct SpanHistograms {
  double end_time_seconds = 0.0;
  std::uint64_t samples = 0;         ///< trajectory samples in the prefix
  std::uint64_t active_sensors = 0;  ///< sensors that saw at least one sample
  /// Per attribute, `bins` values summing to 1 (all zero when the prefix saw nothing).
  std::array<std::vector<double>, kAttributeCount> histograms;

  bool empty() const { return active_sensors == 0; }
};

/// @brief Who made a signature: the scene (or the caller's name for a run assembled in
/// code), a content hash of its inputs and the run's seed. Recorded, never compared.
struct SignatureIdentity {
  std::string scene_name;  ///< must not be empty
  /// Hex hash of the inputs (scene JSON and files); scenes::runPipeline computes one from
  /// the object and the settings when a caller leaves it empty.
  std::string scene_hash;
  std::uint64_t seed = 0;

  /// @throw ConfigError when scene_name is empty.
  void validate() const;
};

/// Statistics of the run that made the signature (informative; never compared).
struct SignatureStats {
  std::uint64_t sensors = 0;
  std::uint64_t surface_samples = 0;
  std::uint64_t particles = 0;  ///< distinct motion particles seen in the space
  std::uint64_t frames = 0;
  double begin_time_seconds = 0.0;
};

/// @brief An interaction signature: the descriptor of one interaction.
///
/// `spans[k]` holds the prefix signature of the first k+1 of `settings.time_spans` equal
/// time spans; `spans.back()` covers the whole capture and is what `distance` compares by
/// default. Deterministic: same inputs and seed give the same bits at any thread count.
struct Signature {
  static constexpr int kFormatVersion = 1;
  int format_version = kFormatVersion;
  std::string scene_name;
  std::string scene_hash;
  std::uint64_t seed = 0;
  SignatureSettings settings;
  SignatureStats stats;
  std::vector<SpanHistograms> spans;

  const SpanHistograms& full() const { return spans.back(); }
};

/// Per-attribute weights of the distance (scene/CLI key `weights`).
struct AttributeWeights {
  /// Paper: dilatation and orientation matter most, shear and vector magnitude little.
  std::array<double, kAttributeCount> w{1.0, 2.0, 0.5, 1.0, 0.5, 2.0};
  /// @throw ConfigError on a negative or non-finite weight, or all weights zero.
  void validate(const std::string& path = "weights") const;
};

/// @brief Checks that a signature holds what the format promises: `settings.time_spans`
/// spans of six histograms of `settings.bins` finite, non-negative values each, every one
/// summing to 1 (to 1e-9) or all zero, and all zero where the span saw no sensor.
/// @param source what to name in the message (a file, "signature 'name'").
/// @throw DataError naming the source, the span, the attribute and the bad value.
void validateSignature(const Signature& sig, const std::string& source);

/// @brief The signature with every `factor` adjacent histogram bins summed into one: the
/// signature an encoder with bins / factor bins would have written (its bins are equal
/// intervals of [0, 1], so the coarse ones are unions of the fine ones). A coarser histogram
/// compares more tolerantly (a shifted peak still overlaps): an option of the analysis
/// commands (`--merge-bins`), measured by `landscape experiments run margin`.
/// @throw ConfigError when factor < 1 or does not divide settings.bins.
Signature mergeBins(const Signature& sig, int factor);

/// @brief Throws IncompatibleError naming the first setting that differs, with both values.
/// Also checks the format version and that both have `spans` of the same count.
void checkComparable(const Signature& a, const Signature& b);

/// @brief Bhattacharyya distance sqrt(1 - Σ sqrt(p_k q_k)) of two unit-sum histograms,
/// in [0, 1]. An all-zero histogram is at distance 0 from another all-zero one and 1 from
/// any other.
double bhattacharyyaDistance(const std::vector<double>& p, const std::vector<double>& q);

/// @brief d = Σ_a w_a D_B(h_a, k_a) / |A| (paper, "Interaction Descriptor").
/// @param span index into spans, or -1 for the full capture.
/// @throw IncompatibleError when the signatures are not comparable; DataError when one is
///        invalid (validateSignature); ConfigError when span is out of range.
double distance(const Signature& a, const Signature& b, const AttributeWeights& weights = {},
                int span = -1);

}  // namespace il::landscape
