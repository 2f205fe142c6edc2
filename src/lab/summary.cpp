#include "lab/summary.h"

#include <cmath>
#include <string>
#include <vector>

#include "lab/summary_metrics.h"

namespace bpm2d {

namespace {

/// The crack-damage estimators at each sampling (lab/metrics.h, src/lab/README.md, "Crack damage").
nlohmann::json spread_json(const CrackDamageSpread& spread) {
  auto mpa = [](const std::array<double, 3>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x / 1e6) : nlohmann::json(nullptr));
    return a;
  };
  const char* names[3] = {"two_segment", "three_segment", "four_segment"};
  nlohmann::json bends, onsets;
  for (int e = 0; e < 3; ++e) {
    bends[names[e]] = mpa(spread.stress[e]);
    onsets[names[e]] = mpa(spread.onset[e]);
  }
  return {{"samplings", {kSpreadSamplings[0], kSpreadSamplings[1], kSpreadSamplings[2]}},
          {"first_bends_MPa", bends},
          {"onsets_MPa", onsets},
          {"dispersion", spread.dispersion},
          {"before_onset_rise_z", spread.before_onset_rise_z},
          {"onset_MPa",
           spread.single_onset ? nlohmann::json(spread.onset_stress / 1e6) : nlohmann::json(nullptr)}};
}

/// What each key means, for a reader of summary.json.
nlohmann::json definitions_json(TestKind kind) {
  nlohmann::json d = {
      {"youngs_modulus_GPa", summary_metric_what("youngs_modulus_GPa")},
      {"poisson_ratio", summary_metric_what("poisson_ratio")},
      {"crack_initiation_MPa", summary_metric_what("crack_initiation_MPa")},
      {"crack_damage_MPa", summary_metric_what("crack_damage_MPa")},
      {"crack_damage_two_segment_MPa", summary_metric_what("crack_damage_two_segment_MPa")},
      {"crack_damage_volumetric_MPa", summary_metric_what("crack_damage_volumetric_MPa")},
      {"crack_damage_volumetric_eq5_MPa", summary_metric_what("crack_damage_volumetric_eq5_MPa")},
      {"tensile_strength_MPa", summary_metric_what("tensile_strength_MPa")},
      {"kinetic_over_strain_energy_max",
       "largest kinetic / strain energy at every tenth sample from 10 % of the peak stress to the peak "
       "(kinetic "
       "energy with the mass and body scaling of the equations of motion)"},
      {"quasi_static", "kinetic_over_strain_energy_max at most 0.01 (a chosen bound)"},
      {"crack_damage_estimator_range_MPa",
       "lowest and highest crack damage over the estimators (first bends of the two-, three- and "
       "four-segment "
       "fits) on every 1st, 2nd and 4th sample, crack_damage_MPa included"},
      {"crack_damage_single_onset", summary_metric_what("crack_damage_single_onset")},
      {"crack_damage_spread",
       "each estimator at each sampling (null: no fit), the counts' dispersion (variance / "
       "mean), and the single onset's stress (null: none)"}};
  if (kind == TestKind::Biaxial)
    for (const char* key : {"peak_strength_MPa", "confining_stress_MPa", "confinement_error_max",
                            "peak_axial_stress_MPa", "residual_strength_MPa"})
      d[key] = summary_metric_what(key);
  if (kind == TestKind::Brazilian)
    d["brazilian_split"] =
        "the cracks after the peak sample; the fraction of them within D/6 of the loaded diameter (the "
        "band); the "
        "band's cracks in the bottom, middle and top thirds of that diameter; through_centre: at least half "
        "in the "
        "band and each third holding one";
  return d;
}

/// A value no elastic solid can have is named rather than left to pass for a result. A number
/// that is not finite is written as null by JSON.
std::vector<std::string> implausible_values(const nlohmann::json& j, const Metrics& m) {
  std::vector<std::string> implausible;
  for (const auto& [key, value] : j.items())
    if (value.is_null() || (value.is_number_float() && !std::isfinite(value.get<double>())))
      implausible.push_back(key + ": not a finite number");
  if (!(m.youngs_modulus > 0.0) || !std::isfinite(m.youngs_modulus))
    implausible.push_back("youngs_modulus_GPa: not positive (no elastic loading was measured)");
  if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
    implausible.push_back("poisson_ratio: outside (-1, 0.5), the range of an isotropic elastic solid");
  if (!(m.peak_stress > 0.0)) implausible.push_back("peak_strength_MPa: not positive");
  return implausible;
}

}  // namespace

nlohmann::json summary_json(const World& w, const PlatenTestResult& r) {
  const Metrics& m = r.metrics;
  nlohmann::json j;
  j["test"] = r.kind == TestKind::Uniaxial    ? "uniaxial"
              : r.kind == TestKind::Brazilian ? "brazilian"
                                              : "biaxial";
  j["particles"] = w.p.size();
  j["bonds_at_start"] = w.bond_count();
  j["bonds_intact_at_end"] = w.intact_bond_count();
  j["specimen_width_mm"] = r.width * 1e3;
  j["specimen_height_mm"] = r.height * 1e3;
  j["time_step_s"] = r.dt;
  j["steps"] = r.steps;
  j["stop_reason"] = r.stop_reason;
  j["dt_over_critical_max"] = r.dt_over_critical_max;
  j["dt_over_critical_max_axial_strain"] = r.dt_over_critical_max_strain;
  if (std::isfinite(r.kinetic_energy_ratio_max)) {  // absent when no checked sample lies before the peak
    j["kinetic_over_strain_energy_max"] = r.kinetic_energy_ratio_max;
    j["quasi_static"] = r.kinetic_energy_ratio_max <= kQuasiStaticRatio;
  }
  j["youngs_modulus_GPa"] = m.youngs_modulus / 1e9;
  j["poisson_ratio"] = m.poisson_ratio;
  j["peak_strength_MPa"] = m.peak_stress / 1e6;
  j["peak_axial_strain"] = m.peak_strain;
  j["crack_initiation_MPa"] = m.crack_initiation / 1e6;
  j["crack_damage_MPa"] = m.crack_damage / 1e6;
  j["crack_damage_two_segment_MPa"] = m.crack_damage_two_segment / 1e6;
  j["crack_damage_volumetric_MPa"] = m.crack_damage_volumetric_2d / 1e6;
  j["crack_damage_volumetric_eq5_MPa"] = m.crack_damage_volumetric_eq5 / 1e6;
  j["crack_initiation_over_peak"] = m.over_peak(m.crack_initiation);
  j["crack_damage_over_peak"] = m.over_peak(m.crack_damage);
  j["crack_damage_two_segment_over_peak"] = m.over_peak(m.crack_damage_two_segment);
  // How much the crack-damage reading owes to its estimator (lab/metrics.h, src/lab/README.md, "Crack
  // damage").
  const CrackDamageSpread spread = crack_damage_spread(r.series, m);
  j["crack_damage_estimator_range_MPa"] = {spread.low / 1e6, spread.high / 1e6};
  j["crack_damage_estimator_range_over_peak"] = {m.over_peak(spread.low), m.over_peak(spread.high)};
  j["crack_damage_single_onset"] = spread.single_onset;
  j["crack_damage_spread"] = spread_json(spread);
  j["cracks_at_peak"] = m.cracks_at_peak;
  j["cracks_tension"] = m.cracks_tension;
  j["cracks_shear"] = m.cracks_shear;
  j["post_peak_drop_seen"] = m.has_peak;
  if (r.kind == TestKind::Brazilian) {
    j["tensile_strength_MPa"] = r.tensile_strength / 1e6;
    j["brazilian_split"] = {
        {"cracks_after_peak", r.split.cracks},
        {"band_fraction", r.split.band_fraction},
        {"band_cracks_by_third", {r.split.band_bottom, r.split.band_centre, r.split.band_top}},
        {"through_centre", r.split.through_centre}};
  }
  if (r.kind == TestKind::Biaxial) {
    // sigma_1 at the peak: the deviatoric peak plus the lateral walls' stress at that sample
    const bool lateral = r.lateral_stress.size() == r.series.size() && !r.series.empty();
    const double s3_peak = lateral ? r.lateral_stress[m.peak_index] : 0.0;
    j["confining_stress_MPa"] = r.confining_stress / 1e6;
    j["confinement_error_max"] = r.confinement_error_max;
    j["confinement_error_max_post_peak"] = r.confinement_error_max_post_peak;
    j["confinement_steps"] = r.confinement_steps;
    j["confinement_cracks"] = r.confinement_cracks;
    j["lateral_stress_at_peak_MPa"] = s3_peak / 1e6;
    j["peak_axial_stress_MPa"] = (m.peak_stress + s3_peak) / 1e6;
    j["residual_strength_MPa"] = r.series.empty() ? 0.0 : r.series.back().axial_stress / 1e6;
  }
  j["clumped_fraction"] = w.clumped_fraction();
  j["clumps"] = w.clumps.size();
  j["joint_planes"] = w.joint_planes.size();
  // Cracks by the kind of pair that broke: within the matrix (mica), at a clump interface, on a
  // joint plane; each split by type.
  nlohmann::json by_kind = nlohmann::json::object();
  for (ContactKind k : {ContactKind::Matrix, ContactKind::ClumpInterface, ContactKind::Joint}) {
    std::int64_t ten = 0, sh = 0;
    for (const CrackEvent& c : w.cracks)
      if (c.kind == k) (c.mode == CrackMode::Tension ? ten : sh)++;
    by_kind[to_string(k)] = {{"tension", ten}, {"shear", sh}, {"total", ten + sh}};
  }
  j["cracks_by_kind"] = by_kind;
  j["definitions"] = definitions_json(r.kind);
  // The key is absent when nothing is implausible.
  if (const std::vector<std::string> implausible = implausible_values(j, m); !implausible.empty())
    j["implausible"] = implausible;
  return j;
}

}  // namespace bpm2d
