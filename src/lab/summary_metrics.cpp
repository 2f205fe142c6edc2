#include "lab/summary_metrics.h"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "lab/format.h"

namespace bpm2d {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A summary key that holds the number itself.
double plain(const nlohmann::json& j, std::string_view name) {
  const auto it = j.find(name);
  return it != j.end() && it->is_number() ? it->get<double>() : kNaN;
}

double tension_crack_fraction(const nlohmann::json& j, std::string_view) {
  const double t = j.value("cracks_tension", 0.0), s = j.value("cracks_shear", 0.0);
  return t + s > 0 ? t / (t + s) : 0.0;
}

double estimator_bound(const nlohmann::json& j, int which) {
  const auto range = j.find("crack_damage_estimator_range_over_peak");
  return range != j.end() ? (*range)[which].get<double>() : kNaN;
}

double single_onset(const nlohmann::json& j, std::string_view) {
  const auto it = j.find("crack_damage_single_onset");
  return it != j.end() ? (it->get<bool>() ? 1.0 : 0.0) : kNaN;
}

double volumetric_over_peak(const nlohmann::json& j, std::string_view) {
  return j.contains("crack_damage_volumetric_MPa") && j.value("peak_strength_MPa", 0.0) > 0.0
             ? j["crack_damage_volumetric_MPa"].get<double>() / j["peak_strength_MPa"].get<double>()
             : kNaN;
}

double split_through_centre(const nlohmann::json& j, std::string_view) {
  const auto split = j.find("brazilian_split");
  return split != j.end() ? ((*split)["through_centre"].get<bool>() ? 1.0 : 0.0) : kNaN;
}

double split_band_fraction(const nlohmann::json& j, std::string_view) {
  const auto split = j.find("brazilian_split");
  return split != j.end() ? (*split)["band_fraction"].get<double>() : kNaN;
}

const std::array<SummaryMetric, 28> kMetrics{{
    {"youngs_modulus_GPa", "GPa", "secant, first sample to first sample at 50 % of peak", &plain},
    {"poisson_ratio", "-", "-d(lateral)/d(axial) over the same range (2D, lateral gauges at mid-height)",
     &plain},
    {"peak_strength_MPa", "MPa",
     "the largest axial stress of the test (biaxial: of the deviatoric stress sigma_1 - sigma_3)", &plain},
    {"peak_axial_strain", "-", "the axial strain at the peak", &plain},
    {"crack_initiation_MPa", "MPa", "axial stress when the crack count reaches 2 % of the count at peak",
     &plain},
    {"crack_damage_MPa", "MPa",
     "start of the crack acceleration: first bend of a continuous three-segment fit of crack count vs axial "
     "strain, "
     "crack initiation to peak, where the crack rate rises beyond 4 sigma of Poisson counting; else the "
     "two-segment "
     "hinge",
     &plain},
    {"crack_damage_two_segment_MPa", "MPa",
     "hinge of a continuous two-segment fit of crack count vs axial strain, crack initiation to peak (the "
     "earlier "
     "crack_damage_MPa)",
     &plain},
    {"crack_damage_volumetric_MPa", "MPa",
     "axial stress at the largest 2D volumetric strain (axial + lateral) before peak", &plain},
    {"crack_damage_volumetric_eq5_MPa", "MPa", "the same with the paper's eq. 5, axial + 2 lateral", &plain},
    {"crack_initiation_over_peak", "-", "crack_initiation_MPa over peak_strength_MPa", &plain},
    {"crack_damage_over_peak", "-", "crack_damage_MPa over peak_strength_MPa", &plain},
    {"crack_damage_two_segment_over_peak", "-", "crack_damage_two_segment_MPa over peak_strength_MPa",
     &plain},
    {"cracks_at_peak", "-", "cracks logged up to the peak sample", &plain},
    {"cracks_tension", "-", "tension cracks logged in the test", &plain},
    {"cracks_shear", "-", "shear cracks logged in the test", &plain},
    {"tensile_strength_MPa", "MPa", "Brazilian: 2 F / (pi D t)", &plain},
    {"clumped_fraction", "-", "the share of the solid area in clumps", &plain},
    {"confining_stress_MPa", "MPa", "biaxial: the confining stress the lateral walls' servo holds", &plain},
    {"confinement_error_max", "-",
     "biaxial: the largest |sigma_3 - confining stress| / confining stress over the samples up to the peak "
     "(confinement_error_max_post_peak: after it)",
     &plain},
    {"peak_axial_stress_MPa", "MPa", "biaxial: sigma_1 at the peak, the deviatoric peak plus sigma_3 there",
     &plain},
    {"residual_strength_MPa", "MPa", "biaxial: the deviatoric stress at the test's last sample (its stop)",
     &plain},
    {"tension_crack_fraction", "-", "cracks_tension over all cracks (0 without cracks)",
     &tension_crack_fraction},
    {"crack_damage_estimator_low_over_peak", "-",
     "the lowest of crack_damage_estimator_range_MPa over peak_strength_MPa",
     [](const nlohmann::json& j, std::string_view) { return estimator_bound(j, 0); }},
    {"crack_damage_estimator_high_over_peak", "-",
     "the highest of crack_damage_estimator_range_MPa over peak_strength_MPa",
     [](const nlohmann::json& j, std::string_view) { return estimator_bound(j, 1); }},
    {"crack_damage_single_onset", "-",
     "true when the crack count has one onset of acceleration: the three- and four-segment fits' earliest "
     "significant bends (4 sigma of counting with the measured dispersion) within 5 % of the peak of each "
     "other, and "
     "the rate before it constant (its halves within 2 sigma); false: the count is convex or ambiguous and "
     "crack_damage_MPa is a property of its estimator",
     &single_onset},
    {"crack_damage_volumetric_over_peak", "-", "crack_damage_volumetric_MPa over peak_strength_MPa",
     &volumetric_over_peak},
    {"brazilian_split_through_centre", "-",
     "brazilian_split's through_centre: at least half of the cracks after the peak within D/6 of the loaded "
     "diameter "
     "and each third of it holding one (a study averages it as 1 and 0)",
     &split_through_centre},
    {"brazilian_split_band_fraction", "-",
     "brazilian_split's band_fraction: the share of the cracks after the peak within D/6 of the loaded "
     "diameter",
     &split_band_fraction},
}};

}  // namespace

std::span<const SummaryMetric> summary_metrics() { return kMetrics; }

const SummaryMetric* find_summary_metric(std::string_view name) {
  for (const SummaryMetric& m : kMetrics)
    if (m.name == name) return &m;
  return nullptr;
}

std::string summary_metric_what(std::string_view name) {
  const SummaryMetric* m = find_summary_metric(name);
  if (m == nullptr) throw std::logic_error("no summary metric '" + std::string(name) + "'");
  return std::string(m->what);
}

std::string unknown_summary_metric(std::string_view name) {
  std::vector<std::string> names;
  for (const SummaryMetric& m : kMetrics) names.emplace_back(m.name);
  std::string msg = "unknown metric '" + std::string(name) + "'";
  if (const std::string near = nearest_name(name, names); !near.empty())
    return msg + " \xE2\x80\x94 did you mean '" + near + "'?";
  msg += "; the metrics are";
  for (std::size_t i = 0; i < names.size(); ++i) msg += (i ? ", " : " ") + names[i];
  return msg;
}

}  // namespace bpm2d
