#pragma once
/// @file
/// @brief Encoding recorded trajectories into an interaction signature (paper, "Encoding
/// Motion Flows").
///
/// ## Histogram conventions (documented choices)
/// - Attribute values are mapped into [0, 1] by m(v) = v / (v + s) with a per-attribute
///   reference scale s recorded in the signature (s maps to 0.5; monotone, never saturates
///   before infinity); orientation o in [-1, 1] maps to (o + 1) / 2. Values are clamped to
///   [0, 1] and a value of exactly 1 falls into the last bin.
/// - A cell contributes w = exp(-(d / r)^2) to the bin of each of its attribute values,
///   d = distance of the cell centre to the closest surface point, r = sensor size. The
///   paper's formula also multiplies by the attribute value t_j; we leave that factor out:
///   it would give an all-zero histogram for a flow without gradient and bias every
///   histogram towards high values, while the distance weight alone already does what the
///   paper wants ("distant motions have less influence").
/// - Per-sensor histograms are not normalised on their own, so that the distance weight
///   keeps its meaning across sensors; the global histogram is the r^3-weighted mean over
///   active sensors, then normalised to unit sum.
/// - Orientation uses the closest surface normal turned towards the cell centre: positive
///   means moving away from the surface, negative approaching it (well defined for triangle
///   soups whose winding is not consistent).

#include <cstdint>
#include <string>
#include <vector>

#include "il/core/closest_point.h"
#include "il/core/progress.h"
#include "il/landscape/recorder.h"
#include "il/landscape/signature.h"

namespace il::landscape {

/// Encoder parameters (scene key `landscape.encoder`).
struct EncoderSettings {
  int field_resolution = 8;  ///< cells per sensor edge (paper: 8; 4 and 16 also used)
  FieldMode field_mode = FieldMode::TimeVariant;
  int bins = 16;       ///< histogram bins over [0, 1]
  int time_spans = 8;  ///< prefix signatures for prediction (paper: N = 8)
  /// Reference scales of tensor_magnitude, dilatation, shear_strain_rate, vorticity and
  /// vector_magnitude, in the units of the cell vector (m/s when time-variant).
  std::array<double, kScaledAttributeCount> scales{1.0, 1.0, 1.0, 1.0, 1.0};

  /// @throw ConfigError naming `<path>.<field>` and the value.
  void validate(const std::string& path = "/landscape/encoder") const;
};

/// The full-capture vector field of one active sensor, for export and inspection.
struct SensorCellData {
  std::int32_t sensor = -1;
  std::vector<std::int32_t> cells;  ///< linear cell index (x fastest) of each active cell
  std::vector<Vec3f> vectors;       ///< cell vector u
  std::vector<std::uint32_t> counts;
  /// Raw (unmapped) attribute values per active cell, in Attribute order.
  std::vector<std::array<float, kAttributeCount>> attributes;
  std::vector<float> weights;  ///< histogram weight exp(-(d/r)^2)
};

struct EncodeResult {
  Signature signature;                 ///< complete: settings, identity, counts, spans
  std::vector<SensorCellData> fields;  ///< filled when asked for, in sensor order
};

/// @brief The comparability settings of signatures made with these sensor, capture and
/// encoder settings (what encode() records).
SignatureSettings signatureSettings(const SensorSettings& sensors, const CaptureSettings& capture,
                                    const EncoderSettings& encoder);

/// @brief Encodes a recorder's samples into a signature whose provenance is complete by
/// construction: the comparability settings come from the recorder's sensor field and
/// capture settings and from `settings`, the counts from the recorder, the identity from
/// the caller.
///
/// TBB-parallel over active sensors; the reduction is deterministic, so the signature's
/// bits do not depend on the thread count.
/// @param keepFields also return the per-sensor fields of the full capture.
/// @throw ConfigError on invalid settings or an identity without a name.
EncodeResult encode(const Recorder& recorder, const SurfaceQuery& surface,
                    const EncoderSettings& settings, const SignatureIdentity& identity,
                    bool keepFields = false, const ProgressFn& progress = {});

/// Maps a raw attribute value into [0, 1] as the file comment says.
float mapAttribute(Attribute a, float value, const EncoderSettings& settings);

}  // namespace il::landscape
