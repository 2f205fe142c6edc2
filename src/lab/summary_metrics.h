// The numbers a run's summary.json gives that studies average, in one table: each metric's name
// (a summary key, or a quantity derived from its keys), unit, meaning, and how it is read from a
// summary. Study files are checked against it (an unknown name gets the nearest one), the study's
// runs.csv, summary.csv and figures read their columns through it, and summary.json takes its
// definitions of these metrics from it.
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>

namespace bpm2d {

struct SummaryMetric {
  std::string_view name;
  std::string_view unit;  ///< "-" when it has none
  std::string_view what;  ///< its definition, as summary.json's "definitions" give it
  /// Its value in a run's summary.json (given the metric's own name, which a plain key reads);
  /// NaN when the summary has none (a uniaxial run asked for a Brazilian split).
  double (*read)(const nlohmann::json& summary, std::string_view name);
  double of(const nlohmann::json& summary) const { return read(summary, name); }
};

/// Every metric, in a fixed order.
std::span<const SummaryMetric> summary_metrics();

/// The metric of this name, or nullptr.
const SummaryMetric* find_summary_metric(std::string_view name);

/// The metric of this name's definition; throws std::logic_error for a name not in the table.
std::string summary_metric_what(std::string_view name);

/// "unknown metric 'x'" with the nearest name, or the list of them when none is near.
std::string unknown_summary_metric(std::string_view name);

}  // namespace bpm2d
