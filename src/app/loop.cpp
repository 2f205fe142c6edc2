#include "app/loop.h"

#include <toml++/toml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "app/calibrate.h"
#include "app/kept_runs.h"
#include "app/output.h"
#include "app/plot.h"
#include "app/run.h"
#include "app/scenario_schema.h"
#include "app/study.h"
#include "app/toml_file.h"
#include "lab/format.h"

namespace bpm2d {

namespace {

using Overrides = std::vector<std::pair<std::string, double>>;

/// What the fit steers by, measured the same way on the data and on a simulated curve: the line
/// axial strain = eps0 + stress / E over a stress window (fractions of the curve's own peak), the
/// peak, the end of closure (Martin) and the pre-peak non-linearity (axial strain at 90 % of peak
/// over the line's value there).
struct Features {
  double E = kNaN, eps0 = kNaN, peak = 0.0, closure = 0.0, nonlin = kNaN, nu = kNaN;
  /// Apparent Poisson's ratio at low stress: -lateral / axial strain at 10 % of the peak. Negative
  /// when the specimen first narrows under load (closing cracks stiff in shear, like GGG's).
  double nu_low = kNaN;
};

Features curve_features(const MeasuredCurve& c, double lo_f, double hi_f) {
  const MeasuredCurve b = loading_branch(c);
  Features f;
  if (b.size() < 3) return f;
  f.peak = b.stress_Pa.back();
  const int n = 24;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, ax = 0, al = 0, aa = 0, alat = 0;
  for (int k = 0; k < n; ++k) {
    const double s = f.peak * (lo_f + (hi_f - lo_f) * k / (n - 1.0));
    const double e = interpolate(b.stress_Pa, b.axial_strain, s);
    const double l = interpolate(b.stress_Pa, b.lateral_strain, s);
    sx += s;
    sy += e;
    sxx += s * s;
    sxy += s * e;
    ax += e;
    al += l;
    aa += e * e;
    alat += e * l;
  }
  if (b.has_lateral) {
    const double d = n * aa - ax * ax;
    if (d > 0) f.nu = -(n * alat - ax * al) / d;
    const double e10 = interpolate(b.stress_Pa, b.axial_strain, 0.1 * f.peak);
    if (e10 > 0) f.nu_low = -interpolate(b.stress_Pa, b.lateral_strain, 0.1 * f.peak) / e10;
  }
  const double den = n * sxx - sx * sx;
  if (den <= 0) return f;
  const double slope = (n * sxy - sx * sy) / den;
  if (slope <= 0) return f;
  f.E = 1.0 / slope;
  f.eps0 = (sy - slope * sx) / n;
  const double s90 = 0.9 * f.peak;
  f.nonlin = interpolate(b.stress_Pa, b.axial_strain, s90) / (f.eps0 + s90 * slope);
  f.closure = martin_regions(c).closure_strain;
  return f;
}

/// One configuration run over the seeds.
struct Eval {
  std::string label;
  Overrides set;
  std::vector<std::vector<Sample>> series;              ///< per seed
  std::vector<CurveError> curve;                        ///< per seed (curve mode)
  std::vector<TargetError> target;                      ///< per seed (targets mode)
  double error = 0.0, scatter = 0.0, peak_error = 0.0;  ///< mean and sample std over seeds
  Features feat;                                        ///< mean over seeds
};

struct Context {
  explicit Context(const LoopOptions& o) : opt(o) {}
  const LoopOptions& opt;
  bool curve_mode = true;
  MeasuredCurve measured;
  MartinRegions R;
  KeyTargets targets;
  double lo_f = 0.3, hi_f = 0.6;  ///< the feature window (the data's E fit window in curve mode)
  Features meas;
  Scenario base;  ///< the scenario the loop varies (calibrated once step 1 is done)
  int runs = 0;
  std::unique_ptr<KeptRuns> kept;  ///< every finished run (OUT/kept_runs)
  nlohmann::json log = nlohmann::json::array();
  bool unfailed = false;  ///< the measured record unloads without failing (curve mode)
};

/// The upper end of the crack damage stress over the peak strength in the laboratory (Bieniawski;
/// the paper's section 4.2 gives 70-85 %).
constexpr double kCrackDamageMaxOverPeak = 0.85;

/// The normal stiffness ratio of bridged cracks (flaws.bridged_normal_ratio) when the loop adds
/// them: a choice, not a fit (one more free parameter than the data's closure can fix).
constexpr double kBridgedNormalRatio = 0.01;

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
double std_of(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}
double finite_or(double v, double d) { return std::isfinite(v) ? v : d; }

Eval evaluate(Context& cx, const Overrides& set, const std::string& label) {
  Eval ev;
  ev.label = label;
  ev.set = set;
  const auto n = static_cast<std::size_t>(std::max(1, cx.opt.seeds));
  ev.series.resize(n);
  run_parallel(n, cx.opt.jobs, [&](std::size_t i) {
    Scenario s = with_overrides(cx.base, set, "loop (" + label + ")");
    s.seed = static_cast<std::uint64_t>(1 + i);
    s.solver.threads = cx.opt.jobs > 1 ? 1 : 0;
    if (const auto taken = cx.kept->find(s)) {
      ev.series[i] = deserialize_series(*taken);
      return;
    }
    World w;
    build_specimen(w, s);
    ev.series[i] = run_platen_test(w, s.test).series;
    cx.kept->keep(s, serialize_series(ev.series[i]));
  });
  cx.runs += static_cast<int>(n);
  std::vector<double> err, perr, E, eps0, peak, clo, nl, nu, nu_low;
  for (const auto& ser : ev.series) {
    if (cx.curve_mode) {
      ev.curve.push_back(curve_error(cx.measured, ser));
      err.push_back(ev.curve.back().error_pct);
      perr.push_back(ev.curve.back().peak_error_pct);
    } else {
      ev.target.push_back(target_error(cx.targets, ser));
      err.push_back(ev.target.back().mean_relative_error_pct);
      double pe = kNaN;
      for (const auto& t : ev.target.back().terms)
        if (t.key == "peak_strength") pe = t.relative_error_pct;
      perr.push_back(pe);
    }
    const Features f = curve_features(from_samples(ser), cx.lo_f, cx.hi_f);
    E.push_back(f.E);
    eps0.push_back(f.eps0);
    peak.push_back(f.peak);
    clo.push_back(f.closure);
    nl.push_back(f.nonlin);
    nu.push_back(f.nu);
    nu_low.push_back(f.nu_low);
  }
  ev.error = mean_of(err);
  ev.scatter = std_of(err);
  ev.peak_error = mean_of(perr);
  ev.feat = {mean_of(E),  mean_of(eps0), mean_of(peak),  mean_of(clo),
             mean_of(nl), mean_of(nu),   mean_of(nu_low)};
  nlohmann::json j = {{"step", label},
                      {"runs", cx.runs},
                      {"error_pct", ev.error},
                      {"error_scatter", ev.scatter},
                      {"peak_error_pct", ev.peak_error},
                      {"E_GPa", ev.feat.E / 1e9},
                      {"eps0_pct", ev.feat.eps0 * 100},
                      {"closure_strain_pct", ev.feat.closure * 100},
                      {"nonlinearity", ev.feat.nonlin},
                      {"nu", ev.feat.nu},
                      {"nu_low", ev.feat.nu_low}};
  nlohmann::json o = nlohmann::json::object();
  for (const auto& [k, v] : set)
    if (k.rfind("flaws.", 0) == 0) o[k] = v;
  j["flaws"] = o;
  cx.log.push_back(j);
  if (cx.opt.progress) {
    std::printf(
        "loop %-22s runs %3d  error %6.2f %% (+-%.2f)  peak error %+6.2f %%  E %.2f GPa  closure %.3f %%\n",
        label.c_str(), cx.runs, ev.error, ev.scatter, ev.peak_error, ev.feat.E / 1e9, ev.feat.closure * 100);
    std::fflush(stdout);
  }
  return ev;
}

/// The fit keeps the evaluation with the smallest error among those whose peak is within 5 % of
/// the data's (the calibration's job is not to be undone by the effect); failing that, the
/// smallest error plus peak error.
bool better(const Eval& a, const Eval& b) {
  const auto ok = [](const Eval& e) {
    return !std::isfinite(e.peak_error) || std::fabs(e.peak_error) <= 5.0;
  };
  if (ok(a) != ok(b)) return ok(a);
  if (ok(a)) return a.error < b.error;
  return a.error + std::fabs(a.peak_error) < b.error + std::fabs(b.peak_error);
}

std::vector<std::string> material_sections(const Scenario& s) {
  std::vector<std::string> m = {"material"};
  if (s.clumps.content > 0.0) m.push_back("clump_material");
  if (s.joints.enabled) m.push_back("joint_material");
  return m;
}

/// The scales and effect parameters the fit varies, as overrides of the calibrated scenario.
struct FitState {
  double e_scale = 1.0, s_scale = 1.0;
  double open_fraction = 0.0, aperture = 0.0, normal_deg = 0.0, concentration = 0.0;
  double bridged = 0.0;    ///< flaws.bridged_normal_ratio
  bool conjugate = false;  ///< flaws.conjugate
  double damage = 0.0;
};

struct Keys {
  std::vector<std::string> modulus, strength;  ///< strength includes the std keys
  std::map<std::string, double> base;          ///< their calibrated values
};

Overrides overrides_of(const Keys& k, const FitState& st) {
  Overrides o;
  for (const auto& key : k.modulus) o.emplace_back(key, k.base.at(key) * st.e_scale);
  for (const auto& key : k.strength) o.emplace_back(key, k.base.at(key) * st.s_scale);
  o.emplace_back("flaws.open_fraction", st.open_fraction);
  o.emplace_back("flaws.aperture_max_um", st.aperture * 1e6);
  o.emplace_back("flaws.normal_deg", st.normal_deg);
  o.emplace_back("flaws.concentration", st.concentration);
  o.emplace_back("flaws.bridged_normal_ratio", st.bridged);
  o.emplace_back("flaws.conjugate", st.conjugate ? 1.0 : 0.0);
  o.emplace_back("flaws.damage_fraction", st.damage);
  return o;
}

/// The candidate effects the particle model can add, by the diagnosis' names.
std::string addable_effect(const std::string& candidate) {
  if (candidate == "initial_crack_closure") return "initial_crack_closure";
  if (candidate == "pre_existing_random_damage" || candidate == "crack_growth_before_peak")
    return "pre_existing_random_damage";
  return "";
}

struct Diagnosis {
  std::string region, component, shape;
  std::vector<Candidate> ranking;
};

/// Key-value targets: the residual is the set of relative errors; each effect's signature is the
/// sign pattern it implies.
Diagnosis diagnose_targets(const TargetError& te) {
  Diagnosis d;
  const TargetTerm* worst = nullptr;
  double clo = 0, ci = 0, cd = 0, peak = 0;
  for (const auto& t : te.terms) {
    if (!worst || std::fabs(t.relative_error_pct) > std::fabs(worst->relative_error_pct)) worst = &t;
    if (t.key == "closure_strain") clo = t.relative_error_pct;
    if (t.key == "crack_initiation") ci = t.relative_error_pct;
    if (t.key == "crack_damage") cd = t.relative_error_pct;
    if (t.key == "peak_strength") peak = t.relative_error_pct;
  }
  static const std::map<std::string, std::string> region = {
      {"closure_strain", "closure (region I)"},
      {"youngs_modulus", "linear elastic (region II)"},
      {"poisson_ratio", "linear elastic (region II)"},
      {"crack_initiation", "crack initiation (II to III)"},
      {"crack_damage", "crack damage (III to IV)"},
      {"peak_strength", "peak strength"},
      {"peak_strain", "peak strain"}};
  d.region = worst ? region.at(worst->key) : "none";
  d.component = worst ? worst->key : "none";
  char buf[256];
  std::snprintf(buf, sizeof buf, "largest relative error: %s %+.1f %%", worst ? worst->key.c_str() : "-",
                worst ? worst->relative_error_pct : 0.0);
  d.shape = buf;
  const auto clip = [](double x) { return std::clamp(x, 0.0, 1.0); };
  d.ranking.push_back({"initial_crack_closure", clip(-clo / 100.0),
                       "the model's closure strain is " + std::to_string(clo) + " % off (short counts)"});
  d.ranking.push_back({"pre_existing_random_damage", 0.5 * clip((ci + cd) / 200.0),
                       "crack initiation and damage in the model late (both positive count)"});
  d.ranking.push_back({"loading_rate", 0.5 * clip(peak / 20.0), "model peak high with the rest matched"});
  std::stable_sort(d.ranking.begin(), d.ranking.end(),
                   [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  return d;
}

nlohmann::json curve_error_json(const CurveError& e) {
  return {{"error_pct", e.error_pct},
          {"axial_rms_pct", e.axial_rms_pct},
          {"lateral_rms_pct", e.lateral_rms_pct},
          {"peak_error_pct", e.peak_error_pct},
          {"levels_skipped", e.levels_skipped},
          {"post_peak_rms_pct", e.post_peak_rms_pct}};
}

nlohmann::json target_error_json(const TargetError& e) {
  nlohmann::json t = nlohmann::json::array();
  for (const auto& x : e.terms)
    t.push_back({{"key", x.key},
                 {"target", x.target},
                 {"simulated", x.simulated},
                 {"relative_error_pct", x.relative_error_pct}});
  return {{"mean_relative_error_pct", e.mean_relative_error_pct}, {"terms", t}};
}

void write_figure(const Context& cx, const Eval& before, const Eval& after, bool added,
                  const std::filesystem::path& out, const std::string& title) {
  std::ostringstream md, bd, ad, rd;
  const auto curve_rows = [](std::ostringstream& o, const std::vector<Sample>& s) {
    for (const Sample& x : s)
      o << x.axial_strain * 100 << ' ' << x.lateral_strain * 100 << ' ' << x.volumetric_eq5() * 100 << ' '
        << x.axial_stress / 1e6 << '\n';
  };
  if (cx.curve_mode)
    for (std::size_t i = 0; i < cx.measured.size(); ++i)
      md << cx.measured.axial_strain[i] * 100 << ' ' << cx.measured.lateral_strain[i] * 100 << ' '
         << cx.measured.volumetric(i) * 100 << ' ' << cx.measured.stress_Pa[i] / 1e6 << '\n';
  curve_rows(bd, before.series.front());
  curve_rows(ad, after.series.front());
  const auto mfile = out / "loop_measured.dat", bfile = out / "loop_before.dat",
             afile = out / "loop_after.dat", rfile = out / "loop_residual.dat";
  if (cx.curve_mode) {
    const CurveError& eb = before.curve.front();
    const CurveError& ea = after.curve.front();
    for (std::size_t i = 0; i < eb.levels.size(); ++i) {
      // After: the same stress level if present (levels above a simulated peak are skipped).
      double aa = NAN, al = NAN;
      for (std::size_t j = 0; j < ea.levels.size(); ++j)
        if (std::fabs(ea.levels[j] - eb.levels[i]) < 1e-6 * eb.levels[i]) {
          aa = ea.axial_residual[j];
          al = ea.lateral_residual[j];
        }
      rd << eb.levels[i] / 1e6 << ' ' << eb.axial_residual[i] * 100 << ' ' << eb.lateral_residual[i] * 100
         << ' ' << (std::isfinite(aa) ? format_number("%.6g", aa * 100) : "NaN") << ' '
         << (std::isfinite(al) ? format_number("%.6g", al * 100) : "NaN") << '\n';
    }
  } else {
    int k = 0;
    for (std::size_t i = 0; i < before.target.front().terms.size(); ++i) {
      const auto& tb = before.target.front().terms[i];
      const auto& ta = after.target.front().terms[i];
      rd << k++ << " \"" << tb.key << "\" " << tb.relative_error_pct << ' ' << ta.relative_error_pct << '\n';
    }
  }
  write_file_atomic(mfile, md.str().empty() ? "NaN NaN NaN NaN\n" : md.str());
  write_file_atomic(bfile, bd.str());
  write_file_atomic(afile, ad.str());
  write_file_atomic(rfile, rd.str());
  const std::string after_name = added ? "after" : "after (rejected)";
  const std::filesystem::path png = out / "loop.png";
  std::ostringstream g;
  g << "set terminal pngcairo size 1500,1000 font 'DejaVu Sans,12'\nset output "
    << gp_quote(png.string() + ".tmp.png") << "\n"
    << "set termoption noenhanced\nset multiplot layout 2,2 title \"" << title
    << "\"\nset grid\nset key right bottom\n"
    << "set xlabel 'strain (%)'\nset ylabel 'axial stress (MPa)'\n"
    << "set title 'axial (right) and lateral (left) strain'\n";
  std::string meas_ax, meas_lat, meas_vol;
  // The strain axes span the measured curve and the simulated pre-peak branches (plus a quarter):
  // a simulated post-peak that widens without bound would otherwise squash the part compared.
  std::string vol_range = "set xrange [*:*]\n";
  if (cx.curve_mode) {
    double slo = 0, shi = 0, vlo = 0, vhi = 0;
    const auto span = [&](double a, double l, double v) {
      slo = std::min({slo, a, l});
      shi = std::max({shi, a, l});
      vlo = std::min(vlo, v);
      vhi = std::max(vhi, v);
    };
    const auto span_all = [&](const MeasuredCurve& c) {
      for (std::size_t i = 0; i < c.size(); ++i)
        span(c.axial_strain[i], c.lateral_strain[i], c.volumetric(i));
    };
    span_all(cx.measured);
    for (const auto* e : {&before, &after}) span_all(loading_branch(from_samples(e->series.front())));
    const double ds = 0.25 * (shi - slo), dv = 0.25 * (vhi - vlo);
    if (ds > 0) g << "set xrange [" << (slo - ds) * 100 << ":" << (shi + ds) * 100 << "]\n";
    if (dv > 0)
      vol_range = "set xrange [" + format_number("%.6g", (vlo - dv) * 100) + ":" +
                  format_number("%.6g", (vhi + dv) * 100) + "]\n";
    meas_ax = gp_quote(mfile) + " u 1:4 w l lw 3 lc rgb '#000000' t 'measured', ";
    meas_lat = cx.measured.has_lateral ? gp_quote(mfile) + " u 2:4 w l lw 3 lc rgb '#000000' notitle, " : "";
    meas_vol =
        cx.measured.has_lateral ? gp_quote(mfile) + " u 3:4 w l lw 3 lc rgb '#000000' t 'measured', " : "";
  } else {
    // Target stresses as horizontal lines, the closure strain as a vertical one.
    const KeyTargets& t = cx.targets;
    int idx = 1;
    for (const auto& [v, name] :
         std::vector<std::pair<double, std::string>>{{t.peak_stress, "peak"},
                                                     {t.crack_initiation_stress, "crack initiation"},
                                                     {t.crack_damage_stress, "crack damage"}})
      if (std::isfinite(v)) {
        g << "set arrow " << idx << " from graph 0, first " << v / 1e6 << " to graph 1, first " << v / 1e6
          << " nohead dt 3 lw 2 lc rgb '#555555'\nset label " << idx + 1 << " 'target " << name
          << "' at graph 0.02, first " << v / 1e6 << " offset 0,0.6\n";
        idx += 2;
      }
    double xmax = 0.0;
    for (const auto* e : {&before, &after})
      for (const Sample& x : e->series.front()) xmax = std::max(xmax, x.axial_strain);
    if (std::isfinite(t.closure_strain)) xmax = std::max(xmax, 1.15 * t.closure_strain);
    g << "set xrange [:" << xmax * 100 << "]\n";
    if (std::isfinite(t.closure_strain))
      g << "set arrow " << idx << " from first " << t.closure_strain * 100 << ", graph 0 to first "
        << t.closure_strain * 100 << ", graph 1 nohead dt 3 lw 2 lc rgb '#2ca02c'\nset label " << idx + 1
        << " 'target end of closure' at first " << t.closure_strain * 100 << ", graph 0.05 offset 0.5,0\n";
  }
  g << "plot " << meas_ax << meas_lat << "" << gp_quote(bfile)
    << " u 1:4 w l lw 2 dt 2 lc rgb '#d62728' t 'before', " << gp_quote(bfile)
    << " u 2:4 w l lw 2 dt 2 lc rgb '#d62728' notitle, " << gp_quote(afile)
    << " u 1:4 w l lw 2 lc rgb '#1f77b4' t '" << after_name << "', " << gp_quote(afile)
    << " u 2:4 w l lw 2 lc rgb '#1f77b4' notitle\nunset arrow\nunset label\n"
    << vol_range << "set title 'volumetric strain (axial + 2 lateral)'\nset xlabel 'volumetric strain (%)'\n"
    << "plot " << meas_vol << "" << gp_quote(bfile) << " u 3:4 w l lw 2 dt 2 lc rgb '#d62728' t 'before', "
    << gp_quote(afile) << " u 3:4 w l lw 2 lc rgb '#1f77b4' t '" << after_name << "'\n";
  if (cx.curve_mode) {
    g << "set xrange [*:*]\nset title 'residual (simulated - measured) at the metric''s stress levels'\n"
      << "set xlabel 'axial stress (MPa)'\nset ylabel 'strain residual (%)'\n"
      << "plot " << gp_quote(rfile) << " u 1:2 w lp lw 2 pt 7 dt 2 lc rgb '#d62728' t 'axial before', "
      << gp_quote(rfile) << " u 1:4 w lp lw 2 pt 7 lc rgb '#1f77b4' t 'axial " << after_name << "'"
      << (cx.measured.has_lateral
              ? ", " + gp_quote(rfile) + " u 1:3 w lp lw 2 pt 6 dt 2 lc rgb '#ff7f0e' t 'lateral before', " +
                    gp_quote(rfile) + " u 1:5 w lp lw 2 pt 6 lc rgb '#9467bd' t 'lateral " + after_name + "'"
              : "")
      << "\n";
  } else {
    g << "set title 'relative error of each target'\nset xlabel ''\nset ylabel 'simulated - target (%)'\n"
      << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8 border "
         "-1\n"
      << "set xtics rotate by -20\nplot " << gp_quote(rfile)
      << " u 3:xtic(2) lc rgb '#d62728' t 'before', '' u 4 lc rgb '#1f77b4' t '" << after_name << "'\n";
  }
  g << "unset multiplot\nset output\n";
  std::string why;
  if (!run_gnuplot(g.str(), png.string() + ".tmp.png", png, why))
    std::fprintf(stderr, "bpm2d: warning: no figure: %s\n", why.c_str());
  for (const auto& f : {mfile, bfile, afile, rfile}) std::filesystem::remove(f);
}

}  // namespace

KeyTargets read_key_targets(const std::filesystem::path& file, std::string* scenario) {
  const std::string src = file.string();
  const toml::table root = parse_toml_file(file, "targets file");
  std::vector<KeyValue> pairs;
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    const int line = static_cast<int>(v.source().begin.line);
    if (key == "name" || key == "source" || key == "scenario") {
      if (!v.is_string())
        throw ScenarioError(src + ":" + std::to_string(line) + ": key '" + key + "' must be a string");
      if (key == "scenario" && scenario) *scenario = **v.as_string();
      continue;
    }
    const auto num = v.value<double>();
    if (!num || v.is_boolean())
      throw ScenarioError(src + ":" + std::to_string(line) + ": key '" + key + "' must be a number");
    pairs.push_back({key, *num, line});
  }
  try {
    return key_targets(pairs, src);
  } catch (const std::runtime_error& e) {
    throw ScenarioError(e.what());
  }
}

void write_curve_csv(const std::filesystem::path& file, const std::vector<Sample>& series) {
  std::ostringstream o;
  o << "axial_strain,lateral_strain,axial_stress_MPa\n";
  o.precision(10);
  for (const Sample& s : series)
    o << s.axial_strain << ',' << s.lateral_strain << ',' << s.axial_stress / 1e6 << '\n';
  write_file_atomic(file, o.str());
}

nlohmann::json run_loop(const LoopOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  Context cx(opt);
  cx.curve_mode = !opt.data.empty();
  if (cx.curve_mode == !opt.targets.empty())
    throw ScenarioError("loop: give one of --data (a measured curve) and --targets (key values)");
  std::string scenario_name = opt.scenario;
  std::string targets_scenario;
  std::filesystem::path input;
  if (cx.curve_mode) {
    input = opt.data;
    cx.measured = read_shared_dataset(opt.data);  // throws "file:line: ..."
    cx.R = martin_regions(cx.measured);
    if (cx.R.fit_to_stress > cx.R.fit_from_stress && cx.R.peak_stress > 0) {
      cx.lo_f = cx.R.fit_from_stress / cx.R.peak_stress;
      cx.hi_f = cx.R.fit_to_stress / cx.R.peak_stress;
    }
    cx.meas = curve_features(cx.measured, cx.lo_f, cx.hi_f);
    cx.meas.closure = cx.R.closure_strain;
    cx.unfailed = unloaded_without_failure(cx.measured);
    if (cx.unfailed) {
      // A record that unloads without failing gives a lower bound on the strength, not the
      // strength. Crack damage (the volumetric reversal; at the maximum when there is none) is at
      // most 85 % of the peak strength (Bieniawski, the paper's section 4.2: 70-85 %), so the
      // model is given the least strength that allows: max(maximum, crack damage / 0.85). The
      // simulated curves' feature window (fractions of their own peak) is scaled to the same
      // stresses as the data's.
      const double cd = std::isfinite(cx.R.crack_damage_stress) ? cx.R.crack_damage_stress : cx.R.peak_stress;
      cx.meas.peak = std::max(cx.R.peak_stress, cd / kCrackDamageMaxOverPeak);
      cx.lo_f *= cx.R.peak_stress / cx.meas.peak;
      cx.hi_f *= cx.R.peak_stress / cx.meas.peak;
    }
    if (opt.progress) {
      for (const auto& c : cx.measured.columns) std::printf("loop: read %s\n", c.c_str());
      std::printf("loop: measured E %.2f GPa, nu %.3f, peak %.2f MPa, closure to %.3f %% axial strain\n",
                  cx.R.E_linear / 1e9, cx.R.nu_linear, cx.R.peak_stress / 1e6, 100 * cx.R.closure_strain);
    }
  } else {
    input = opt.targets;
    cx.targets = read_key_targets(opt.targets, &targets_scenario);
    if (scenario_name.empty()) scenario_name = targets_scenario;
    cx.meas.peak = cx.targets.peak_stress;
    cx.meas.closure = cx.targets.closure_strain;
    cx.meas.E = cx.targets.youngs_modulus;
  }
  if (scenario_name.empty()) scenario_name = "biotite_ucs";
  const std::filesystem::path out =
      opt.out_dir.empty() ? std::filesystem::path("captures") / ("loop_" + input.stem().string())
                          : opt.out_dir;
  check_output_folder(out);
  std::filesystem::create_directories(out);
  cx.kept = std::make_unique<KeptRuns>(out / "kept_runs", opt.resume);
  const std::filesystem::path ref = (cx.curve_mode || targets_scenario.empty() || !opt.scenario.empty())
                                        ? std::filesystem::current_path() / "x"
                                        : std::filesystem::absolute(opt.targets);
  Scenario base = load_base_scenario(ref, scenario_name);
  Overrides size;
  if (opt.width_mm > 0) size.emplace_back("specimen.width_mm", opt.width_mm);
  if (opt.height_mm > 0) size.emplace_back("specimen.height_mm", opt.height_mm);
  base = with_overrides(base, size, base.source + " (loop specimen)");
  cx.base = base;
  nlohmann::json rep;
  rep["input"] = input.string();
  rep["mode"] = cx.curve_mode ? "measured curve" : "key-value targets";
  rep["scenario"] = base.name;
  rep["specimen_mm"] = {base.specimen.width * 1e3, base.specimen.height * 1e3};
  rep["seeds"] = opt.seeds;
  if (cx.curve_mode) {
    rep["columns_read"] = cx.measured.columns;
    rep["notes"] = cx.measured.notes;
    rep["measured"] = {{"peak_MPa", cx.R.peak_stress / 1e6},
                       {"peak_strain", cx.R.peak_strain},
                       {"E_linear_GPa", cx.R.E_linear / 1e9},
                       {"nu_linear", cx.R.nu_linear},
                       {"closure_end_MPa", cx.R.closure_stress / 1e6},
                       {"closure_end_strain", cx.R.closure_strain},
                       {"crack_initiation_MPa", finite_or(cx.R.crack_initiation_stress / 1e6, -1)},
                       {"crack_damage_MPa", finite_or(cx.R.crack_damage_stress / 1e6, -1)},
                       {"has_post_peak", cx.R.has_post_peak},
                       {"unloaded_without_failure", cx.unfailed},
                       {"eps0_intercept", cx.meas.eps0},
                       {"nonlinearity", cx.meas.nonlin},
                       {"nu_window", cx.meas.nu},
                       {"nu_at_10pct_of_peak", finite_or(cx.meas.nu_low, -99)},
                       {"regions_notes", cx.R.notes}};
  } else {
    rep["notes"] = cx.targets.notes;
  }

  // 1. Calibration to E, nu, peak and crack initiation (the targets the data gives).
  const std::vector<std::string> sections = material_sections(base);
  CalibrationSpec spec;
  spec.name = "loop_calibration";
  spec.source = input.string();
  spec.base = cx.base;
  spec.seeds = std::max(1, opt.seeds);
  spec.jobs = opt.jobs;
  spec.max_runs = std::max(spec.seeds, opt.max_runs / 2);
  spec.iterations = 2;
  for (const auto& sec : sections) {
    spec.modulus_keys.push_back(sec + ".Ec_GPa");
    spec.modulus_keys.push_back(sec + ".pb_Ec_GPa");
    spec.ratio_keys.push_back(sec + ".kn_ks");
    spec.ratio_keys.push_back(sec + ".pb_kn_ks");
    spec.strength_keys.push_back(sec + ".pb_tensile_MPa");
    spec.strength_keys.push_back(sec + ".pb_shear_MPa");
  }
  spec.std_keys = {"material.pb_tensile_std_MPa", "material.pb_shear_std_MPa"};
  const auto target = [&](const char* k, double v, double tol) {
    spec.targets[k] = v;
    spec.tolerance[k] = tol;
  };
  if (cx.curve_mode) {
    target("youngs_modulus_GPa", cx.R.E_linear / 1e9, 0.05);
    if (cx.R.has_lateral && cx.R.nu_linear >= 0.1 && cx.R.nu_linear <= 0.45)
      target("poisson_ratio", cx.R.nu_linear, 0.02);
    target("peak_strength_MPa", cx.meas.peak / 1e6, 0.03);
    const double ci = cx.R.crack_initiation_stress / cx.R.peak_stress;
    if (!cx.unfailed && std::isfinite(ci) && ci > 0.1 && ci < 0.9)
      target("crack_initiation_over_peak", ci, 0.04);
    if (cx.unfailed)
      rep["strength_target"] = {
          {"MPa", cx.meas.peak / 1e6},
          {"why", "the record unloads without failing at " + format_number("%.1f", cx.R.peak_stress / 1e6) +
                      " MPa; crack damage (" +
                      format_number("%.1f", finite_or(cx.R.crack_damage_stress, cx.R.peak_stress) / 1e6) +
                      " MPa, the maximum when the volumetric strain does not reverse) is at most "
                      "85 % of the strength (paper section 4.2), so the model gets the least "
                      "strength that allows; the peak error counts only a simulated peak below "
                      "the measured maximum"}};
  } else {
    if (std::isfinite(cx.targets.youngs_modulus))
      target("youngs_modulus_GPa", cx.targets.youngs_modulus / 1e9, 0.05);
    if (std::isfinite(cx.targets.poisson_ratio)) target("poisson_ratio", cx.targets.poisson_ratio, 0.02);
    if (std::isfinite(cx.targets.peak_stress))
      target("peak_strength_MPa", cx.targets.peak_stress / 1e6, 0.03);
    if (std::isfinite(cx.targets.crack_initiation_stress) && std::isfinite(cx.targets.peak_stress))
      target("crack_initiation_over_peak", cx.targets.crack_initiation_stress / cx.targets.peak_stress, 0.04);
  }
  nlohmann::json cal = {{"targets", spec.targets}};
  int cal_taken = 0;
  if (opt.calibrate && !spec.targets.empty()) {
    if (opt.progress)
      std::printf("loop: calibrating %s to %s\n", base.name.c_str(), input.filename().string().c_str());
    spec.resume = opt.resume;
    const CalibrationResult cr = run_calibration(spec, out / "calibration");
    cal_taken = cr.taken;
    cx.runs += cr.runs;
    Overrides set(cr.parameters.begin(), cr.parameters.end());
    cx.base = with_overrides(cx.base, set, base.source + " (loop calibration)");
    cal["reached"] = cr.reached;
    cal["unreached"] = cr.unreached;
    cal["achieved"] = cr.achieved;
    cal["parameters"] = cr.parameters;
    cal["runs"] = cr.runs;
  } else {
    cal["skipped"] = true;
  }
  rep["calibration"] = cal;
  write_file_atomic(out / "calibrated.toml", scenario_to_toml(cx.base));

  // The fit's keys and their calibrated values.
  Keys keys;
  for (const auto& sec : sections) {
    keys.modulus.push_back(sec + ".Ec_GPa");
    keys.modulus.push_back(sec + ".pb_Ec_GPa");
    keys.strength.push_back(sec + ".pb_tensile_MPa");
    keys.strength.push_back(sec + ".pb_shear_MPa");
  }
  keys.strength.push_back("material.pb_tensile_std_MPa");
  keys.strength.push_back("material.pb_shear_std_MPa");
  for (const auto* v : {&keys.modulus, &keys.strength})
    for (const auto& k : *v) keys.base[k] = number_in_scenario(cx.base, k);

  // 2. Before: the calibrated model, no effect, with its moduli and strength scales polished by
  // the same steps the effect fit takes (so that before and after get the same care).
  Eval before = evaluate(cx, overrides_of(keys, FitState{}), "before 1");
  {
    FitState st, best_st;
    Eval ev = before;
    for (int it = 1; it < opt.before_iterations; ++it) {
      const double damp = it == 1 ? 1.0 : 0.6;
      if (std::isfinite(cx.meas.E) && ev.feat.E > 0)
        st.e_scale *= std::clamp(cx.meas.E / ev.feat.E, 0.5, 2.0);
      if (cx.meas.peak > 0 && ev.feat.peak > 0)
        st.s_scale *= std::clamp(std::pow(cx.meas.peak / ev.feat.peak, damp), 0.5, 2.0);
      ev = evaluate(cx, overrides_of(keys, st), "before " + std::to_string(it + 1));
      if (better(ev, before)) {
        before = ev;
        best_st = st;
      }
    }
    for (const auto& k : keys.modulus) keys.base[k] *= best_st.e_scale;
    for (const auto& k : keys.strength) keys.base[k] *= best_st.s_scale;
    Overrides polished;
    for (const auto* v : {&keys.modulus, &keys.strength})
      for (const auto& k : *v) polished.emplace_back(k, keys.base.at(k));
    cx.base = with_overrides(cx.base, polished, base.source + " (loop before)");
    write_file_atomic(out / "calibrated.toml", scenario_to_toml(cx.base));
  }

  // Without an E in the data (DanBa's key values) the fit keeps the calibrated model's E: the
  // flaws must not soften the rock beyond its closure.
  if (!std::isfinite(cx.meas.E)) {
    cx.meas.E = before.feat.E;
    rep["E_held_at_calibrated_GPa"] = before.feat.E / 1e9;
  }

  // 3. Trace: the residual's region, component and shape; the candidates ranked.
  Diagnosis dg;
  if (cx.curve_mode) {
    const ResidualDiagnosis d = diagnose(cx.measured, cx.R, before.curve.front());
    dg = {d.region, d.component, d.shape, d.ranking};
    rep["residual_decomposition"] = {{"axial_L", d.axial_L},        {"axial_H", d.axial_H},
                                     {"axial_Q", d.axial_Q},        {"lateral_L", d.lateral_L},
                                     {"lateral_H", d.lateral_H},    {"lateral_Q", d.lateral_Q},
                                     {"significant", d.significant}};
  } else {
    dg = diagnose_targets(before.target.front());
  }
  nlohmann::json ranking = nlohmann::json::array();
  for (const auto& c : dg.ranking)
    ranking.push_back({{"effect", c.effect}, {"score", c.score}, {"reason", c.reason}});
  rep["candidates"] = ranking;
  rep["residual_region"] = dg.region;
  rep["residual_component"] = dg.component;
  rep["residual_signature"] = dg.shape;

  // 4. Add the best-ranked effect the model has; fit it; 5. keep it if it beats the scatter.
  const double rbar = 0.5 * base.specimen.rmin * (1.0 + base.specimen.rmax_over_rmin);
  const double threshold_score = 0.1;
  Eval best_after = before;
  std::string effect_added = "none";
  nlohmann::json effect_parameters = nlohmann::json::object();
  nlohmann::json tried = nlohmann::json::array();
  std::vector<std::string> skipped;
  std::vector<std::string> done_effects;
  Eval best_rejected;
  bool have_rejected = false;
  for (const auto& cand : dg.ranking) {
    if (cand.score < threshold_score) break;
    const std::string eff = addable_effect(cand.effect);
    if (eff.empty()) {
      if (cand.effect != "none") skipped.push_back(cand.effect);
      continue;
    }
    if (std::find(done_effects.begin(), done_effects.end(), eff) != done_effects.end()) continue;
    done_effects.push_back(eff);
    FitState st;
    // A specimen that first narrows under load (negative apparent Poisson's ratio at low stress)
    // has closing cracks stiff in shear and compliant in normal: bridged cracks, in two conjugate
    // sets at +-45 deg where such closure narrows the specimen most. Unbridged cracks only widen it.
    const bool bridged =
        eff == "initial_crack_closure" && std::isfinite(cx.meas.nu_low) && cx.meas.nu_low < 0.0;
    const double max_open = bridged ? 0.7 : 0.4;  // bridged cracks keep their bonds
    std::string form;
    if (eff == "initial_crack_closure") {
      const double clo = std::clamp(finite_or(cx.meas.closure, 1e-3), 2e-5, 1e-2);
      st.aperture = clo * 2.0 * rbar / 0.45;  // closure strain ~ 0.45 a / (2 R) (measured, below)
      st.concentration = 4.0;
    }
    if (eff == "initial_crack_closure" && bridged) {
      st.bridged = kBridgedNormalRatio;
      st.conjugate = true;
      st.normal_deg = 45.0;
      st.open_fraction = 0.3;
      form = "bridged cracks in conjugate sets (normal stiffness x " +
             format_number("%.2g", kBridgedNormalRatio) +
             "): the measured specimen narrows at first, apparent Poisson's ratio " +
             format_number("%.3f", cx.meas.nu_low) + " at 10 % of its peak";
    } else if (eff == "initial_crack_closure") {
      form = "open, unbonded cracks";
      // Cracks perpendicular to the load close first (Martin's region I), so the open cracks start
      // concentrated about the loading axis; with joint planes, along the foliation (normals
      // perpendicular to the planes). The concentration is then steered by Poisson's ratio: an
      // isotropic set widens the specimen as it closes, an aligned one hardly.
      st.normal_deg = base.joints.enabled ? base.joints.dip_deg : 0.0;
      st.open_fraction = 0.15;
    } else {
      st.damage = 0.1;
    }
    Eval best{};
    bool have = false;
    // The update is a small model fitted through the runs so far (least squares through the
    // origin, pooled): with p the effect's fraction (open or damaged) and a the aperture,
    //   log(E / (e_scale E_before)) = alpha_E p,  log(peak / (s_scale peak_before)) = alpha_P p,
    //   eps0 - eps0_before = c p a,  closure strain = k a,  nonlinearity - before = beta p.
    // Each step solves it for the data's values; moves are limited to a factor of 2.
    struct Through {
      double sxx = 0, sxy = 0;
      void add(double x, double y) {
        if (std::isfinite(x) && std::isfinite(y)) {
          sxx += x * x;
          sxy += x * y;
        }
      }
      double slope(double prior) const { return sxx > 0 ? sxy / sxx : prior; }
    } fit_aE, fit_aP, fit_c, fit_k, fit_b;
    const double d2 = 2.0 * rbar;
    double a_lo = 0.0, a_hi = 1.0, prev_a = 0.0, prev_closure = 0.0;  // aperture bracket, m
    const Features& fb = before.feat;
    const double want_eps0 = cx.meas.eps0 - fb.eps0, want_nl = cx.meas.nonlin - fb.nonlin;
    if (eff == "initial_crack_closure" && cx.curve_mode && want_eps0 > 0)
      st.open_fraction = std::clamp(want_eps0 * d2 / (0.55 * st.aperture), 0.02, max_open);
    if (!bridged) {  // First guess of the scales: bonds lost to flaws soften and weaken the
                     // specimen, about E ~ exp(-1.6 p) and peak ~ exp(-4 p) (measured on the
                     // biotite specimens). Bridged cracks lose no bond: the scales start at 1.
      const double p0 = eff == "initial_crack_closure" ? st.open_fraction : st.damage;
      if (std::isfinite(cx.meas.E)) st.e_scale = std::exp(1.6 * p0);
      if (cx.meas.peak > 0) st.s_scale = std::exp(4.0 * p0);
    }
    const auto limit = [](double next, double prev, double lo, double hi) {
      return std::clamp(std::clamp(next, 0.5 * prev, 2.0 * prev), lo, hi);
    };
    for (int it = 0; it < opt.fit_iterations && cx.runs + opt.seeds <= opt.max_runs + 4 * opt.seeds; ++it) {
      Eval ev = evaluate(cx, overrides_of(keys, st), eff + " " + std::to_string(it + 1));
      if (!have || better(ev, best)) {
        best = ev;
        have = true;
      }
      const bool closure = eff == "initial_crack_closure";
      const double p = closure ? st.open_fraction : st.damage;
      const Features& f = ev.feat;
      fit_aE.add(p, std::log(f.E / (st.e_scale * fb.E)));
      fit_aP.add(p, std::log(f.peak / (st.s_scale * fb.peak)));
      if (closure) {
        fit_c.add(p * st.aperture, f.eps0 - fb.eps0);
        fit_k.add(st.aperture, f.closure);
        // The aperture is bracketed: a run whose closure falls short raises the lower end, one past
        // the data's (or one whose closure fell although the aperture grew: its cracks no longer
        // close before the peak, and Martin's closure end moves back to the start) the upper end.
        const bool fell = prev_a > 0 && st.aperture > prev_a && f.closure < prev_closure;
        if (f.closure < cx.meas.closure && !fell)
          a_lo = std::max(a_lo, st.aperture);
        else
          a_hi = std::min(a_hi, st.aperture);
        prev_a = st.aperture;
        prev_closure = f.closure;
        const double k = fit_k.slope(0.45 / d2);
        double next = k > 0 && cx.meas.closure > 0 ? cx.meas.closure / k : st.aperture;
        if (a_lo > 0 && a_hi < 1.0)
          next = std::sqrt(a_lo * a_hi);
        else if (next <= a_lo)
          next = 1.5 * a_lo;
        else if (next >= a_hi)
          next = a_hi / 1.5;
        if (cx.meas.closure > 0) st.aperture = limit(next, st.aperture, 1e-9, 1e-3);
        const double c = fit_c.slope(0.55 / d2);
        if (cx.curve_mode && c > 0 && want_eps0 > 0)
          st.open_fraction = limit(want_eps0 / (c * st.aperture), st.open_fraction, 0.01, max_open);
        // Bridged: the concentration at +-45 deg narrows the specimen at low stress, so it is
        // steered by the low-stress Poisson's ratio; otherwise by the linear window's.
        const double nu_m = bridged ? cx.meas.nu_low : cx.meas.nu, nu_s = bridged ? f.nu_low : f.nu;
        if (std::isfinite(nu_m) && std::isfinite(nu_s))
          st.concentration = std::clamp(st.concentration + 20.0 * (nu_s - nu_m), 0.0, 16.0);
      } else {
        // Random damage shows most in the lateral strain: Poisson's ratio beyond what the
        // stiffness ratios gave; without lateral data, the axial non-linearity.
        const bool lat = std::isfinite(cx.meas.nu) && std::isfinite(f.nu) && std::isfinite(fb.nu);
        fit_b.add(p, lat ? f.nu - fb.nu : f.nonlin - fb.nonlin);
        const double want = lat ? cx.meas.nu - fb.nu : want_nl;
        const double b = fit_b.slope(0.0);
        if (b > 0 && want > 0)
          st.damage = limit(want / b, st.damage, 0.005, 0.6);
        else
          st.damage = std::min(0.6, st.damage * 1.5);
      }
      // Scales: a ratio step on the last run (E and peak follow the moduli and strengths in
      // proportion), corrected for the change of the effect's fraction by the pooled slopes.
      const double dp = (closure ? st.open_fraction : st.damage) - p;
      // After the first step the peak's ratio is damped (power 0.6): a small specimen's peak
      // scatters by several percent between evaluations, and a full step would chase it.
      const double lo = it == 0 ? 0.25 : 0.7, hi = it == 0 ? 4.0 : 1.4, damp = it == 0 ? 1.0 : 0.6;
      if (std::isfinite(cx.meas.E) && f.E > 0)
        st.e_scale *= std::clamp(cx.meas.E / f.E * std::exp(-fit_aE.slope(0.0) * dp), lo, hi);
      if (cx.meas.peak > 0 && f.peak > 0)
        st.s_scale *=
            std::clamp(std::pow(cx.meas.peak / f.peak, damp) * std::exp(-fit_aP.slope(0.0) * dp), lo, hi);
    }
    if (!have) break;
    const double scatter = std::max(before.scatter, best.scatter);
    const double gain = before.error - best.error;
    const double needed = std::max(scatter, 0.05 * before.error);
    // The parameters of the best evaluation, read back from its overrides.
    nlohmann::json params = nlohmann::json::object();
    for (const auto& [k, v] : best.set) {
      if (eff == "initial_crack_closure" &&
          (k == "flaws.open_fraction" || k == "flaws.aperture_max_um" || k == "flaws.normal_deg" ||
           k == "flaws.concentration" || (bridged && k == "flaws.bridged_normal_ratio")))
        params[k.substr(6)] = v;
      if (eff == "pre_existing_random_damage" && k == "flaws.damage_fraction") params[k.substr(6)] = v;
    }
    if (bridged) params["conjugate"] = true;
    for (const auto& [k, v] : best.set)
      if (k == keys.modulus.front())
        params["moduli_scale"] = v / keys.base.at(k);
      else if (k == keys.strength.front())
        params["strengths_scale"] = v / keys.base.at(k);
    const bool accepted = gain > needed;
    tried.push_back({{"effect", eff},
                     {"from_candidate", cand.effect},
                     {"form", form},
                     {"error_pct", best.error},
                     {"error_scatter", best.scatter},
                     {"peak_error_pct", best.peak_error},
                     {"gain_pct", gain},
                     {"needed_pct", needed},
                     {"accepted", accepted},
                     {"parameters", params}});
    if (!accepted && (!have_rejected || best.error < best_rejected.error)) {
      best_rejected = best;
      have_rejected = true;
    }
    if (accepted && (effect_added == "none" || best.error < best_after.error)) {
      best_after = best;
      effect_added = eff;
      effect_parameters = params;
      break;  // the best-ranked effect that works is the answer
    }
  }

  rep["effects_tried"] = tried;
  rep["not_in_model"] = skipped;
  rep["effect_added"] = effect_added;
  rep["effect_parameters"] = effect_parameters;
  rep["error_before"] = before.error;
  rep["error_after"] = best_after.error;
  rep["error_scatter_before"] = before.scatter;
  rep["peak_error_before"] = before.peak_error;
  rep["peak_error_after"] = best_after.peak_error;
  if (cx.curve_mode) {
    rep["before"] = curve_error_json(before.curve.front());
    rep["after"] = curve_error_json(best_after.curve.front());
  } else {
    rep["before"] = target_error_json(before.target.front());
    rep["after"] = target_error_json(best_after.target.front());
  }
  rep["metric"] =
      cx.curve_mode
          ? "RMS of axial and lateral strain residuals at 40 stress levels (5-95 % of measured peak) "
            "over the measured peak strain, combined as sqrt((a^2 + l^2) / 2), percent; mean over seeds"
          : "mean |relative error| over the given key values, percent; mean over seeds";
  rep["fit_log"] = cx.log;
  rep["runs"] = cx.runs;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rep["wall_time_s"] = wall;
  write_file_atomic(out / "loop-report.json", rep.dump(2) + "\n");
  const std::string title = input.filename().string() + ": error " + format_number("%.1f", before.error) +
                            " % -> " + format_number("%.1f", best_after.error) + " % (" + effect_added +
                            "), peak error " + format_number("%+.1f", before.peak_error) + " -> " +
                            format_number("%+.1f", best_after.peak_error) + " %";
  const bool added = effect_added != "none";
  // When nothing was kept, the figure shows the best rejected fit, labelled so.
  const Eval* shown = added ? &best_after : (have_rejected ? &best_rejected : &before);
  write_curve_csv(out / "before_seed1.csv", before.series.front());
  write_curve_csv(out / "after_seed1.csv", shown->series.front());
  write_figure(cx, before, *shown, added || !have_rejected, out, title);
  if (opt.progress)
    std::printf(
        "loop: error %.2f %% -> %.2f %% (%s); peak error %+.2f %% -> %+.2f %%; %d runs (%d of them "
        "taken from the kept runs), %.0f s; %s\n",
        before.error, best_after.error, effect_added.c_str(), before.peak_error, best_after.peak_error,
        cx.runs, cx.kept->taken() + cal_taken, wall, (out / "loop-report.json").string().c_str());
  return rep;
}

}  // namespace bpm2d
