#include "app/envelope.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "app/output.h"
#include "app/plot.h"
#include "app/study.h"
#include "lab/envelope.h"
#include "lab/format.h"
#include "lab/measured_curve.h"
#include "lab/study.h"

namespace bpm2d {

namespace {

const std::vector<std::string> kEnvelopeMetrics = {
    "peak_axial_stress_MPa", "peak_strength_MPa",     "youngs_modulus_GPa",
    "poisson_ratio",         "crack_initiation_MPa",  "crack_damage_MPa",
    "residual_strength_MPa", "confinement_error_max", "tension_crack_fraction"};

StudySpec envelope_study(const EnvelopeSpec& e) {
  if (e.base.specimen.shape != SpecimenShape::Rectangle)
    throw ScenarioError(e.base.source +
                        ": bpm2d envelope confines a rectangle between lateral walls; this "
                        "scenario's specimen is a disk");
  std::vector<double> c = e.confinements;
  std::sort(c.begin(), c.end());
  c.erase(std::unique(c.begin(), c.end()), c.end());
  if (c.size() < 2)
    throw ScenarioError("--confinement: an envelope needs at least two distinct confining stresses");
  if (c.front() < 0.0) throw ScenarioError("--confinement: a confining stress is not negative (MPa)");
  StudySpec s;
  s.name = "envelope_" + e.base.name;
  s.source = e.base.source;
  s.base = e.base;
  s.base.test.kind = TestKind::Biaxial;
  if (s.base.test.stop_strain_over_peak <= 0.0)
    s.base.test.stop_strain_over_peak = kEnvelopeStopStrainOverPeak;
  s.seeds = e.seeds;
  s.first_seed = e.first_seed;
  s.jobs = e.jobs;
  s.metrics = kEnvelopeMetrics;
  s.x_keys = {"test.confining_stress_MPa"};
  s.x_values = c;
  s.x_label = "confining stress sigma_3 (MPa)";
  s.keep_runs = true;
  return s;
}

/// Every run's (sigma_3, sigma_1 at the peak), Pa, from the study's runs.csv.
std::vector<EnvelopePoint> envelope_points(const std::filesystem::path& runs_csv) {
  const Table t = read_table(runs_csv);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(t.header.begin(), t.header.end(), name);
    if (it == t.header.end()) throw std::runtime_error(runs_csv.string() + ": no column " + name);
    return static_cast<std::size_t>(it - t.header.begin());
  };
  const std::size_t cx = column("x"), c1 = column("peak_axial_stress_MPa");
  std::vector<EnvelopePoint> points;
  for (const auto& row : t.rows) {
    double s3 = 0.0, s1 = 0.0;
    if (!parse_number(row.at(cx), s3) || !parse_number(row.at(c1), s1))
      throw std::runtime_error(runs_csv.string() + ": a row without numbers in x and peak_axial_stress_MPa");
    points.push_back({s3 * 1e6, s1 * 1e6});
  }
  return points;
}

nlohmann::json fits_json(const MohrCoulombFit& mc, const HoekBrownFit& hb) {
  return {{"mohr_coulomb",
           {{"valid", mc.valid},
            {"ucs_MPa", mc.ucs / 1e6},
            {"ucs_se_MPa", mc.se_ucs / 1e6},
            {"q", mc.q},
            {"q_se", mc.se_q},
            {"friction_angle_deg", mc.friction_deg},
            {"friction_angle_se_deg", mc.se_friction_deg},
            {"cohesion_MPa", mc.cohesion / 1e6},
            {"cohesion_se_MPa", mc.se_cohesion / 1e6},
            {"rms_MPa", mc.rms / 1e6}}},
          {"hoek_brown",
           {{"valid", hb.valid},
            {"sigma_ci_MPa", hb.sigma_ci / 1e6},
            {"sigma_ci_se_MPa", hb.se_sigma_ci / 1e6},
            {"m_i", hb.m_i},
            {"m_i_se", hb.se_m_i},
            {"rms_MPa", hb.rms / 1e6}}}};
}

void write_envelope_files(const StudySpec& s, const std::vector<EnvelopePoint>& points,
                          const MohrCoulombFit& mc, const HoekBrownFit& hb,
                          const std::filesystem::path& out) {
  // Per confinement: runs, mean and sample standard deviation of sigma_1 (the study's own
  // statistics; the points are its runs, in runs.csv's order), and both fits there.
  StudyPlan plan = s;
  plan.metrics = {"peak_axial_stress_MPa"};
  const std::vector<StudyRun> runs = study_runs(plan);
  if (runs.size() != points.size())
    throw std::runtime_error("bpm2d envelope: runs.csv holds " + std::to_string(points.size()) +
                             " runs, not " + std::to_string(runs.size()));
  std::ostringstream csv, dat;
  csv << "sigma3_MPa,runs,sigma1_peak_mean_MPa,sigma1_peak_sd_MPa,mohr_coulomb_MPa,hoek_brown_MPa\n";
  for (const StudyPointStats& st :
       study_statistics(plan, runs, [&](std::size_t i, std::size_t) { return points[i].sigma1; })) {
    const double s3 = plan.x_values[st.x] * 1e6, mean = st.mean[0], sd = st.sd[0];
    csv << significant(s3 / 1e6, 6) << ',' << st.runs << ',' << significant(mean / 1e6, 6) << ','
        << significant(sd / 1e6, 6) << ','
        << (mc.valid ? significant(mohr_coulomb_sigma1(mc, s3) / 1e6, 6) : std::string("nan")) << ','
        << (hb.valid ? significant(hoek_brown_sigma1(hb, s3) / 1e6, 6) : std::string("nan")) << '\n';
    dat << s3 / 1e6 << ' ' << mean / 1e6 << ' ' << sd / 1e6 << '\n';
  }
  dat << "\n\n";
  for (const EnvelopePoint& p : points) dat << p.sigma3 / 1e6 << ' ' << p.sigma1 / 1e6 << '\n';
  write_file_atomic(out / "envelope.csv", csv.str());
  const std::filesystem::path dat_path = out / "envelope.dat";
  write_file_atomic(dat_path, dat.str());

  nlohmann::json j = fits_json(mc, hb);
  j["scenario"] = s.base.name;
  j["runs"] = points.size();
  j["confinements_MPa"] = s.x_values;
  j["seeds"] = s.seeds;
  j["stop_strain_over_peak"] = s.base.test.stop_strain_over_peak;
  j["definitions"] = {
      {"points",
       "each run's sigma_3 (the confinement its lateral walls' servo holds) and sigma_1 at its peak "
       "(summary.json peak_axial_stress_MPa: the deviatoric peak plus sigma_3 there)"},
      {"mohr_coulomb",
       "least squares sigma_1 = ucs + q sigma_3 over every run; sin(phi) = (q - 1) / (q + 1), "
       "c = ucs / (2 sqrt(q)); standard errors from the regression, propagated to first order"},
      {"hoek_brown",
       "intact rock (s = 1, a = 0.5): least squares (sigma_1 - sigma_3)^2 = sigma_ci^2 + m_i "
       "sigma_ci sigma_3 over every run (Hoek and Brown 1980); rms of sigma_1"}};
  write_file_atomic(out / "envelope.json", j.dump(2) + "\n");

  // The figure: every run, the means with their seed bars, both fitted envelopes.
  const double top = plan.x_values.back();
  std::ostringstream g;
  const std::filesystem::path png = out / "envelope.png";
  g << "set terminal pngcairo size 900,650 font 'DejaVu Sans,12' enhanced\n"
    << "set output " << gp_quote(png.string() + ".tmp.png") << "\n"
    << "set title \"" << s.base.name << ": biaxial peak strength, " << s.seeds
    << " seeds per confinement\" noenhanced\n"
    << "set xlabel '{/Symbol s}_3, confining stress (MPa)'\nset ylabel '{/Symbol s}_1 at the peak (MPa)'\n"
    << "set grid\nset key top left\nset xrange [" << -0.05 * top << ":" << 1.05 * top << "]\n"
    << "set samples 200\n";
  if (mc.valid) g << "mc(x) = " << mc.ucs / 1e6 << " + " << mc.q << " * x\n";
  if (hb.valid)
    g << "hb(x) = x + sqrt(" << hb.m_i * hb.sigma_ci / 1e6 << " * x + "
      << (hb.sigma_ci / 1e6) * (hb.sigma_ci / 1e6) << ")\n";
  g << "plot " << gp_quote(dat_path) << " index 1 w p pt 6 ps 1.2 lc rgb '#888888' t 'each run', \\\n     "
    << gp_quote(dat_path) << " index 0 w yerrorbars pt 7 ps 1.5 lc rgb '#1f3b73' t 'mean +/- sd over seeds'";
  if (mc.valid)
    g << ", \\\n     mc(x) w l lw 2 lc rgb '#c0392b' t sprintf('Mohr-Coulomb: c = %.2f MPa, {/Symbol f} = "
         "%.1f deg', "
      << mc.cohesion / 1e6 << ", " << mc.friction_deg << ")";
  if (hb.valid)
    g << ", \\\n     hb(x) w l lw 2 dt 2 lc rgb '#27ae60' t sprintf('Hoek-Brown: {/Symbol s}_{ci} = %.1f "
         "MPa, m_i = %.1f', "
      << hb.sigma_ci / 1e6 << ", " << hb.m_i << ")";
  g << "\nset output\n";
  std::string why;
  if (!run_gnuplot(g.str(), png.string() + ".tmp.png", png, why))
    throw FigureFailed("bpm2d envelope: no envelope.png: " + why);
}

}  // namespace

std::filesystem::path run_envelope(const EnvelopeSpec& e, const std::filesystem::path& out_arg) {
  const StudySpec s = envelope_study(e);
  const std::filesystem::path out = run_study(s, out_arg, true, e.resume);
  const std::vector<EnvelopePoint> points = envelope_points(out / "runs.csv");
  const MohrCoulombFit mc = fit_mohr_coulomb(points);
  const HoekBrownFit hb = fit_hoek_brown(points);
  write_envelope_files(s, points, mc, hb, out);
  if (mc.valid)
    std::printf(
        "Mohr-Coulomb: UCS %.2f +/- %.2f MPa, q %.3f, friction angle %.1f +/- %.1f deg, cohesion %.2f +/- "
        "%.2f MPa (rms %.2f MPa)\n",
        mc.ucs / 1e6, mc.se_ucs / 1e6, mc.q, mc.friction_deg, mc.se_friction_deg, mc.cohesion / 1e6,
        mc.se_cohesion / 1e6, mc.rms / 1e6);
  else
    std::printf("Mohr-Coulomb: no fit with a positive friction angle (q = %.3f)\n", mc.q);
  if (hb.valid)
    std::printf("Hoek-Brown: sigma_ci %.2f +/- %.2f MPa, m_i %.2f +/- %.2f (rms %.2f MPa)\n",
                hb.sigma_ci / 1e6, hb.se_sigma_ci / 1e6, hb.m_i, hb.se_m_i, hb.rms / 1e6);
  else
    std::printf("Hoek-Brown: no fit (the line's intercept is not positive)\n");
  return out;
}

}  // namespace bpm2d
