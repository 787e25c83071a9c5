#pragma once
/// @file
/// @brief SVG pictures of analysis results: precision-recall curves, a labelled 2-D
/// embedding scatter, and a distance-matrix heat map. Same plain-SVG style as
/// signature_plot.h; every file is written atomically.

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "il/analysis/distance_matrix.h"

namespace il::analysis {

/// One curve of a precision-recall plot.
struct PrCurve {
  std::string name;
  std::vector<double> recall, precision;  ///< same length; non-finite points are skipped
};

/// The `*Svg` functions return the document (for a page that inlines it, e.g. report.h);
/// the `write*Svg` ones write the same document to a file, atomically.

/// @brief Precision (y) against recall (x), both on [0, 1], one coloured polyline with
/// markers per curve (`<g class="curve">`, empty for a curve without a finite point) and a
/// legend; the page grows to fit the legend.
std::string prCurvesSvg(std::span<const PrCurve> curves, const std::string& title);
void writePrCurvesSvg(const std::filesystem::path& path, std::span<const PrCurve> curves,
                      const std::string& title);

/// @brief Scatter of the first two columns of `coordinates` (a single column plots on
/// y = 0), centred, one scale for both axes, one colour per label with a legend, each point
/// annotated with its name. Rows with a non-finite coordinate are not drawn; the caption
/// counts them.
/// @throw DataError when names, labels and rows differ in count.
std::string embeddingSvg(const Eigen::MatrixXd& coordinates, std::span<const std::string> names,
                         std::span<const std::string> labels, const std::string& title);
void writeEmbeddingSvg(const std::filesystem::path& path, const Eigen::MatrixXd& coordinates,
                       std::span<const std::string> names, std::span<const std::string> labels,
                       const std::string& title);

/// @brief Heat map of `d`, rows and columns ordered by label (stable: items of one label
/// keep their order), white = 0 to dark blue = the largest finite value (grey: NaN), with
/// class boundaries and labels. Above 300 items a cell shows the mean of a block of items.
/// @throw DataError when labels differ in count from the matrix.
std::string distanceMatrixSvg(const DistanceMatrix& d, std::span<const std::string> names,
                              std::span<const std::string> labels, const std::string& title);
void writeDistanceMatrixSvg(const std::filesystem::path& path, const DistanceMatrix& d,
                            std::span<const std::string> names, std::span<const std::string> labels,
                            const std::string& title);

/// One line of a line chart: a value per x position (non-finite values are gaps).
struct ChartSeries {
  std::string name;
  std::vector<double> values;
};

/// @brief A line chart over categorical x positions (`xLabels`, evenly spaced), y from 0 to
/// the largest finite value, one coloured polyline with markers per series and a legend.
/// For parameter sweeps (the experiments' `parameters`, `field_resolution`).
/// @throw DataError when a series has another length than `xLabels`.
std::string lineChartSvg(std::span<const std::string> xLabels, std::span<const ChartSeries> series,
                         const std::string& title, const std::string& xTitle,
                         const std::string& yTitle);

/// Indices 0..n-1 stably sorted by label (the heat map's order).
std::vector<std::size_t> orderByLabel(std::span<const std::string> labels);

}  // namespace il::analysis
