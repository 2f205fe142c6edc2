#include "app/output.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "app/summary_metrics.h"
#include "lab/format.h"
#include "lab/input_file.h"
#include "lab/measured_curve.h"

namespace bpm2d {

void check_output_folder(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  const std::string name = "output folder '" + dir.string() + "'";
  std::error_code ec;
  const fs::path abs = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  for (const char* pseudo : {"/proc", "/sys", "/dev"}) {
    const fs::path root(pseudo);
    if (std::mismatch(root.begin(), root.end(), abs.begin(), abs.end()).first == root.end())
      throw InputError(name + " is under " + root.string() + ", which holds no files of results");
  }
  // The folder, or the nearest part of its path that exists: a run creates the rest.
  fs::path at = abs;
  while (!at.empty() && !fs::exists(at, ec) && at.has_parent_path() && at.parent_path() != at)
    at = at.parent_path();
  const fs::file_status st = fs::status(at, ec);
  if (!fs::is_directory(st)) {
    throw InputError(name + (at == abs ? " is a file, not a folder"
                                       : ": '" + at.string() + "' on its path is a file, not a folder"));
  }
  if (::access(at.c_str(), W_OK | X_OK) != 0) {
    throw InputError(name + ": " + (at == abs ? "it" : "'" + at.string() + "'") +
                     " cannot be written into: " + std::strerror(errno));
  }
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp.string() + "'");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp);
      throw std::runtime_error("write failed for '" + tmp.string() + "'");
    }
  }
  std::filesystem::rename(tmp, path);
}

namespace {}  // namespace

std::string series_csv(const PlatenTestResult& r) {
  std::ostringstream o;
  o << "# compression positive; lateral expansion negative; volumetric_2d = axial + lateral;"
       " volumetric_eq5 = axial + 2 lateral (paper eq. 5, cylinder form)\n";
  o << "step,time_s,axial_strain,lateral_strain,volumetric_strain_2d,volumetric_strain_eq5,"
       "axial_stress_MPa,platen_force_N_per_m,cracks_tension,cracks_shear,cracks_total\n";
  for (const Sample& s : r.series) {
    o << s.step << ',' << format_number("%.9g", s.time) << ',' << format_number("%.9g", s.axial_strain) << ','
      << format_number("%.9g", s.lateral_strain) << ',' << format_number("%.9g", s.volumetric_2d()) << ','
      << format_number("%.9g", s.volumetric_eq5()) << ',' << format_number("%.9g", s.axial_stress / 1e6)
      << ',' << format_number("%.9g", s.platen_force) << ',' << s.cracks_tension << ',' << s.cracks_shear
      << ',' << s.cracks() << '\n';
  }
  return o.str();
}

std::vector<Sample> read_series_csv(const std::filesystem::path& path) {
  const Table t = read_table(path);
  if (t.header.size() != 11 || t.header[0] != "step")
    throw std::runtime_error(path.string() + ":" + std::to_string(t.header_line) +
                             ": expected the series.csv header");
  std::vector<Sample> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const auto& f = t.rows[r];
    double v[11];
    bool ok = f.size() == 11;
    for (std::size_t c = 0; ok && c < 11; ++c) ok = parse_number(f[c], v[c]);
    if (!ok)
      throw std::runtime_error(path.string() + ":" + std::to_string(t.lines[r]) +
                               ": expected 11 numbers (step, time_s, ..., cracks_total)");
    Sample s;
    s.step = static_cast<std::int64_t>(v[0]);
    s.time = v[1];
    s.axial_strain = v[2];
    s.lateral_strain = v[3];
    s.axial_stress = v[6] * 1e6;
    s.platen_force = v[7];
    s.cracks_tension = static_cast<std::int64_t>(v[8]);
    s.cracks_shear = static_cast<std::int64_t>(v[9]);
    out.push_back(s);
  }
  return out;
}

std::string cracks_csv(const World& w, const PlatenTestResult& r) {
  std::ostringstream o;
  o << "step,time_s,axial_strain,axial_stress_MPa,x_mm,y_mm,normal_x,normal_y,length_mm,type,"
       "contact_kind,particle_a,particle_b\n";
  auto sample = r.series.begin();
  for (const CrackEvent& c : w.cracks) {
    const std::int64_t step = c.step - r.start_step;
    // A crack's step is the step count when its step began, so the first sample past it counts it
    // (the log is in step order). A crack after the last sample (none in a finished test) takes
    // the last one.
    while (sample != r.series.end() && sample->step <= step) ++sample;
    const Sample* at = sample != r.series.end() ? &*sample : (r.series.empty() ? nullptr : &r.series.back());
    o << step << ',' << format_number("%.9g", c.time - r.start_time) << ','
      << format_number("%.9g", at ? at->axial_strain : 0.0) << ','
      << format_number("%.9g", at ? at->axial_stress / 1e6 : 0.0) << ','
      << format_number("%.6f", c.position.x() * 1e3) << ',' << format_number("%.6f", c.position.y() * 1e3)
      << ',' << format_number("%.6f", c.normal.x()) << ',' << format_number("%.6f", c.normal.y()) << ','
      << format_number("%.6f", c.length * 1e3) << ',' << to_string(c.mode) << ',' << to_string(c.kind) << ','
      << c.a << ',' << c.b << '\n';
  }
  return o.str();
}

nlohmann::json summary_json(const World& w, const PlatenTestResult& r) {
  const Metrics& m = r.metrics;
  nlohmann::json j;
  j["test"] = r.kind == TestKind::Uniaxial ? "uniaxial" : "brazilian";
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
  {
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
    j["crack_damage_spread"] = {
        {"samplings", {kSpreadSamplings[0], kSpreadSamplings[1], kSpreadSamplings[2]}},
        {"first_bends_MPa", bends},
        {"onsets_MPa", onsets},
        {"dispersion", spread.dispersion},
        {"before_onset_rise_z", spread.before_onset_rise_z},
        {"onset_MPa",
         spread.single_onset ? nlohmann::json(spread.onset_stress / 1e6) : nlohmann::json(nullptr)}};
  }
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
  j["definitions"] = {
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
  if (r.kind == TestKind::Brazilian)
    j["definitions"]["brazilian_split"] =
        "the cracks after the peak sample; the fraction of them within D/6 of the loaded diameter (the "
        "band); the "
        "band's cracks in the bottom, middle and top thirds of that diameter; through_centre: at least half "
        "in the "
        "band and each third holding one";
  // A value no elastic solid can have is named here rather than left to pass for a result (the
  // key is absent when there is none). A number that is not finite is written as null by JSON.
  std::vector<std::string> implausible;
  for (const auto& [key, value] : j.items())
    if (value.is_null() || (value.is_number_float() && !std::isfinite(value.get<double>())))
      implausible.push_back(key + ": not a finite number");
  if (!(m.youngs_modulus > 0.0) || !std::isfinite(m.youngs_modulus))
    implausible.push_back("youngs_modulus_GPa: not positive (no elastic loading was measured)");
  if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
    implausible.push_back("poisson_ratio: outside (-1, 0.5), the range of an isotropic elastic solid");
  if (!(m.peak_stress > 0.0)) implausible.push_back("peak_strength_MPa: not positive");
  if (!implausible.empty()) j["implausible"] = implausible;
  return j;
}

}  // namespace bpm2d
