// Closing the loop with measured data (issue #5): the readers, the loading branch, Martin's
// regions, the error metric and the diagnosis, on files and synthetic curves with known answers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "lab/loop_analysis.h"
#include "lab/measured_curve.h"

namespace bpm2d {
namespace {

namespace fs = std::filesystem;

/// Writes text to a fresh file in the temporary directory and returns its path.
fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path p =
      fs::temp_directory_path() / ("bpm2d_test_loop_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

/// The message of the runtime_error that f throws ("" if none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

/// shared/data beside the clone (CI), else /work/shared/data; empty when neither exists.
fs::path shared_data() {
  const fs::path beside = fs::path(__FILE__).parent_path().parent_path().parent_path() / "shared" / "data";
  if (fs::exists(beside / "SOURCES.md")) return beside;
  if (fs::exists("/work/shared/data/SOURCES.md")) return "/work/shared/data";
  return {};
}

#define NEED_SHARED_DATA()                                                 \
  const fs::path data = shared_data();                                     \
  if (data.empty()) GTEST_SKIP() << "shared/data is not beside the clone"; \
  (void)0

bool has_note(const MeasuredCurve& c, const std::string& part) {
  for (const auto& n : c.notes)
    if (n.find(part) != std::string::npos) return true;
  return false;
}

// --- synthetic curves with known features ------------------------------------------------------

struct Synth {
  double E = 20e9, nu = 0.25;
  double closure_c = 0.0, closure_s0 = 5e6;  ///< axial += c (1 - exp(-sigma / s0))
  double axial_b = 0.0, axial_from = 60e6;   ///< axial += b max(0, sigma - from)^2
  double lat_a = 0.0, lat_from = 40e6;       ///< lateral -= a max(0, sigma - from)^2
  double peak = 100e6;
  bool post_peak = true;
  bool lateral = true;
};

MeasuredCurve synth(const Synth& p) {
  MeasuredCurve c;
  c.source = "synthetic";
  c.has_lateral = p.lateral;
  auto add = [&](double s, double ea, double el) {
    c.stress_Pa.push_back(s);
    c.axial_strain.push_back(ea);
    c.lateral_strain.push_back(p.lateral ? el : 0.0);
    c.line.push_back(static_cast<int>(c.stress_Pa.size()));
  };
  double ea = 0, el = 0;
  for (int i = 0; i <= 1000; ++i) {
    const double s = p.peak * i / 1000.0;
    const double da = std::max(0.0, s - p.axial_from), dl = std::max(0.0, s - p.lat_from);
    ea = s / p.E + p.closure_c * (1.0 - std::exp(-s / p.closure_s0)) + p.axial_b * da * da;
    el = -p.nu * s / p.E - p.lat_a * dl * dl;
    add(s, ea, el);
  }
  if (p.post_peak)
    for (int i = 1; i <= 100; ++i) add(p.peak * (1.0 - 0.4 * i / 100.0), ea + 1e-5 * i, el - 2e-5 * i);
  return c;
}

std::vector<Sample> to_samples(const MeasuredCurve& c) {
  std::vector<Sample> s;
  for (std::size_t i = 0; i < c.size(); ++i) {
    Sample a;
    a.step = static_cast<std::int64_t>(i);
    a.axial_strain = c.axial_strain[i];
    a.lateral_strain = c.lateral_strain[i];
    a.axial_stress = c.stress_Pa[i];
    s.push_back(a);
  }
  return s;
}

// --- the reader ----------------------------------------------------------------------------------

TEST(LoopReader, UnitsCommentsAndNotes) {
  const fs::path p = write_temp("good.csv",
                                "# measured curve, units in the column names\n"
                                "\n"
                                "time_s, axial_strain_pct, lateral_strain_microstrain, axial_stress_kPa\n"
                                "0, 0.00, 0, 0\n"
                                "# a comment between rows\n"
                                "1, 0.01, -25, 2000\n"
                                "2, 0.02, -50, 4000\n"
                                "3, 0.03, -75, 6000\n"
                                "4, 0.04, -100, 8000\n");
  const MeasuredCurve c = read_measured_csv(p);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_TRUE(c.has_lateral);
  EXPECT_NEAR(c.axial_strain[1], 1e-4, 1e-15);
  EXPECT_NEAR(c.lateral_strain[1], -2.5e-5, 1e-15);
  EXPECT_NEAR(c.stress_Pa[1], 2e6, 1e-6);
  EXPECT_NEAR(c.stress_Pa[4], 8e6, 1e-6);
  EXPECT_EQ(c.line[0], 4);
  EXPECT_EQ(c.line[1], 6);  // the comment line is counted
  EXPECT_TRUE(has_note(c, "axial_strain_pct (percent"));
  EXPECT_TRUE(has_note(c, "lateral_strain_microstrain (microstrain"));
  EXPECT_TRUE(has_note(c, "axial_stress_kPa (kPa"));
  EXPECT_TRUE(has_note(c, "ignored columns: time_s"));
  fs::remove(p);
}

TEST(LoopReader, GigapascalPercentAndNoLateral) {
  const fs::path p = write_temp("gpa.csv",
                                "Axial_Strain_Percent,axial_stress_GPa\n"
                                "0,0\n0.1,0.02\n0.2,0.04\n0.3,0.06\n0.4,0.08\n0.5,0.09\n");
  const MeasuredCurve c = read_measured_csv(p);
  EXPECT_FALSE(c.has_lateral);
  EXPECT_NEAR(c.axial_strain[5], 5e-3, 1e-15);
  EXPECT_NEAR(c.stress_Pa[5], 90e6, 1e-3);
  EXPECT_TRUE(has_note(c, "axial_stress_GPa (GPa"));
  EXPECT_TRUE(has_note(c, "no lateral_strain column"));
  fs::remove(p);
}

TEST(LoopReader, MissingColumnNamesTheHeaderLine) {
  const fs::path p = write_temp("missing.csv", "# c\naxial_strain,lateral_strain\n0,0\n1,1\n");
  const std::string e = error_of([&] { read_measured_csv(p); });
  EXPECT_NE(e.find(p.string() + ":2: missing column"), std::string::npos) << e;
  EXPECT_NE(e.find("axial_stress"), std::string::npos) << e;
  fs::remove(p);
}

TEST(LoopReader, BadUnitSuffix) {
  const fs::path p = write_temp("psi.csv", "axial_strain,axial_stress_psi\n0,0\n");
  EXPECT_NE(error_of([&] { read_measured_csv(p); }).find(":1: column 'axial_stress_psi': unknown unit"),
            std::string::npos);
  const fs::path q = write_temp("bare.csv", "axial_strain,axial_stress\n0,0\n");
  EXPECT_NE(error_of([&] { read_measured_csv(q); }).find("needs a unit suffix"), std::string::npos);
  fs::remove(p);
  fs::remove(q);
}

TEST(LoopReader, NonNumericCellNamesTheLine) {
  const fs::path p = write_temp("nan.csv",
                                "axial_strain,lateral_strain,axial_stress_MPa\n"
                                "0,0,0\n1e-4,-2e-5,2\n2e-4,abc,4\n3e-4,-6e-5,6\n4e-4,-8e-5,8\n");
  const std::string e = error_of([&] { read_measured_csv(p); });
  EXPECT_NE(e.find(p.string() + ":4: column 'lateral_strain': 'abc' is not a number"), std::string::npos)
      << e;
  fs::remove(p);
}

TEST(LoopReader, EmptyFiles) {
  const fs::path p = write_temp("empty.csv", "");
  EXPECT_NE(error_of([&] { read_measured_csv(p); }).find(p.string() + ":1: empty file"), std::string::npos);
  const fs::path q = write_temp("comments.csv", "# nothing\n# here\n");
  EXPECT_NE(error_of([&] { read_measured_csv(q); }).find(":2: empty file"), std::string::npos);
  const fs::path r = write_temp("header.csv", "# x\naxial_strain,axial_stress_MPa\n");
  EXPECT_NE(error_of([&] { read_measured_csv(r); }).find(":2: no data rows"), std::string::npos);
  const fs::path s = write_temp("short.csv", "axial_strain,axial_stress_MPa\n0,0\n1e-4,1\n");
  EXPECT_NE(error_of([&] { read_measured_csv(s); }).find("at least 5"), std::string::npos);
  EXPECT_NE(error_of([] { read_measured_csv("/nonexistent/bpm2d.csv"); }).find("cannot open"),
            std::string::npos);
  for (const auto& f : {p, q, r, s}) fs::remove(f);
}

TEST(LoopReader, StrainBackwardsWhileStressRisesIsAnError) {
  // Stress 0..20 MPa; the axial strain rises to row 10 and then falls: garbage at row 11 (line 13).
  std::string text = "axial_strain,axial_stress_MPa\n";
  for (int i = 0; i <= 20; ++i)
    text += std::to_string(1e-4 * (i <= 10 ? i : 20 - i)) + "," + std::to_string(i) + "\n";
  const fs::path p = write_temp("garbage.csv", text);
  const std::string e = error_of([&] { read_measured_csv(p); });
  EXPECT_NE(e.find(p.string() + ":13: axial strain goes backwards while the stress rises"), std::string::npos)
      << e;
  EXPECT_NE(e.find("at line 12"), std::string::npos) << e;
  fs::remove(p);
}

TEST(LoopReader, UnloadReloadIsNotAnError) {
  // Load to 10 MPa, unload to 4, reload to 15: strains follow the stress down and up again.
  std::string text = "axial_strain,axial_stress_MPa\n";
  auto row = [&](double s, double e) { text += std::to_string(e) + "," + std::to_string(s) + "\n"; };
  for (int i = 0; i <= 10; ++i) row(i, 1e-4 * i);
  for (int i = 9; i >= 4; --i) row(i, 1e-3 - 0.8e-4 * (10 - i));
  for (int i = 5; i <= 15; ++i) row(i, 1e-3 - 0.8e-4 * 6 + 0.8e-4 * (i - 4) + (i > 10 ? 2e-5 * (i - 10) : 0));
  const fs::path p = write_temp("loop.csv", text);
  const MeasuredCurve c = read_measured_csv(p);
  std::string note;
  const MeasuredCurve b = loading_branch(c, &note);
  EXPECT_NE(note.find("1 unload-reload loop removed"), std::string::npos) << note;
  for (std::size_t i = 1; i < b.size(); ++i) EXPECT_GT(b.stress_Pa[i], b.stress_Pa[i - 1]);
  EXPECT_NEAR(b.stress_Pa.back(), 15e6, 1.0);
  fs::remove(p);
}

// --- the three shared datasets -------------------------------------------------------------------

double peak_MPa(const MeasuredCurve& c) { return c.stress_Pa[c.peak_index()] / 1e6; }

TEST(LoopSharedData, Mancos) {
  NEED_SHARED_DATA();
  const MeasuredCurve c = read_shared_dataset(data / "mancos-shale" / "Mancos_Unconf100_PL7_derived_SI.csv");
  EXPECT_TRUE(c.has_lateral);
  EXPECT_TRUE(has_note(c, "radial_strain as lateral"));
  EXPECT_NEAR(peak_MPa(c), 26.9, 0.03 * 26.9);
  EXPECT_NEAR(c.axial_strain[c.peak_index()], 0.0069, 0.05 * 0.0069);
  EXPECT_LT(c.lateral_strain[c.peak_index()], 0.0);  // lateral expansion negative
}

TEST(LoopSharedData, GggGranite) {
  NEED_SHARED_DATA();
  for (const char* f : {"uniGGG57d.csv", "uniGGG57d.txt"}) {
    const MeasuredCurve c = read_shared_dataset(data / "ggg-granite" / f);
    EXPECT_TRUE(c.has_lateral) << f;
    EXPECT_NEAR(peak_MPa(c), 100.7, 0.01 * 100.7) << f;
    EXPECT_NEAR(c.axial_strain[c.peak_index()], 0.006845, 1e-5) << f;  // the gauge, Defax
  }
}

TEST(LoopSharedData, UclSixTests) {
  NEED_SHARED_DATA();
  const struct {
    const char* name;
    double peak;
  } tests[] = {{"25_u1", 21.7}, {"25_u2", 23.7},  {"80_u1", 79.9},
               {"80_u3", 90.5}, {"DG1_u1", 31.9}, {"DG1_u2", 29.5}};
  for (const auto& t : tests) {
    const MeasuredCurve c =
        read_shared_dataset(data / "ucl-uniaxial" / (std::string(t.name) + "_reduced_stress_strain.csv"));
    EXPECT_TRUE(c.has_lateral) << t.name;
    EXPECT_NEAR(peak_MPa(c), t.peak, 0.02 * t.peak) << t.name;
    EXPECT_TRUE(has_note(c, "zero at contact")) << t.name;
    EXPECT_NEAR(c.axial_strain.front(), 0.0, 1e-15) << t.name;
  }
}

TEST(LoopSharedData, MancosLoadingBranchDropsTheTwoLoops) {
  NEED_SHARED_DATA();
  const MeasuredCurve c = read_shared_dataset(data / "mancos-shale" / "Mancos_Unconf100_PL7_derived_SI.csv");
  std::string note;
  const MeasuredCurve b = loading_branch(c, &note);
  EXPECT_NE(note.find("2 unload-reload loops removed"), std::string::npos) << note;
  EXPECT_NE(note.find("post-peak"), std::string::npos) << note;
  // Definition: the stress envelope, strictly increasing up to the peak.
  for (std::size_t i = 1; i < b.size(); ++i) ASSERT_GT(b.stress_Pa[i], b.stress_Pa[i - 1]);
  EXPECT_NEAR(b.stress_Pa.back() / 1e6, peak_MPa(c), 1e-9);
  // The loops themselves are gone: the first unloading starts near 7.3-7.5 MPa (line ~1236) and
  // goes down to about 3.5 MPa; no branch row after it lies below 7 MPa.
  for (std::size_t i = 0; i < b.size(); ++i)
    if (b.line[i] > 1260) {
      EXPECT_GT(b.stress_Pa[i], 7e6) << "line " << b.line[i];
    }
  // Along the envelope the axial strain only grows, apart from noise (2e-5 of strain).
  double emax = b.axial_strain.front();
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_GT(b.axial_strain[i], emax - 2e-5) << "line " << b.line[i];
    emax = std::max(emax, b.axial_strain[i]);
  }
}

// --- Martin's regions
// ------------------------------------------------------------------------------

Synth martin_synth() {
  Synth p;
  p.closure_c = 5e-4;  // closure: compliant strain 5e-4 with s0 = 5 MPa
  // Axial linearity ends (tangent modulus 90 % of E) at 85 MPa: 2 b (85 - 60) MPa = 1 / (9 E).
  p.axial_b = 1.0 / (9.0 * p.E * 2.0 * 25e6);
  // Lateral departs at 40 MPa; the volumetric strain axial + 2 lateral turns at 80 MPa:
  // (1 - 2 nu) / E + 2 b (80 - 60) - 4 a (80 - 40) = 0.
  p.lat_a = ((1.0 - 2.0 * p.nu) / p.E + 2.0 * p.axial_b * 20e6) / (4.0 * 40e6);
  return p;
}

TEST(LoopMartin, SyntheticKnownRegions) {
  const Synth p = martin_synth();
  const MartinRegions R = martin_regions(synth(p));
  // Closure ends where the tangent modulus 1 / (1/E + c/s0 exp(-s/s0)) reaches 0.9 E:
  // s = s0 ln(9 c E / s0) = 14.45 MPa. Tolerance 3 % of peak (the +-5 % smoothing window).
  const double closure = p.closure_s0 * std::log(9.0 * p.closure_c * p.E / p.closure_s0);
  EXPECT_NEAR(R.closure_stress / 1e6, closure / 1e6, 3.0);
  EXPECT_NEAR(R.closure_strain, closure / p.E + p.closure_c * (1 - std::exp(-closure / p.closure_s0)),
              0.05 * R.peak_strain);
  EXPECT_NEAR(R.linear_end_stress / 1e6, 85.0, 3.0);
  EXPECT_NEAR(R.E_linear / p.E, 1.0, 0.05);
  EXPECT_NEAR(R.nu_linear, p.nu, 0.03);
  EXPECT_NEAR(R.crack_initiation_stress / 1e6, 40.0, 3.0);
  EXPECT_TRUE(R.volumetric_reversal);
  EXPECT_NEAR(R.crack_damage_stress / 1e6, 80.0, 2.0);
  EXPECT_NEAR(R.peak_stress / 1e6, 100.0, 1e-9);
  EXPECT_TRUE(R.has_post_peak);
  EXPECT_NEAR(R.post_peak_last_stress / 1e6, 60.0, 1e-6);
  EXPECT_LT(R.initial_modulus, 0.5 * p.E);  // the mean over the first 5 % of peak
}

TEST(LoopMartin, LinearCurveHasNoClosure) {
  Synth p;
  const MartinRegions R = martin_regions(synth(p));
  EXPECT_NEAR(R.closure_stress, 0.0, 1e-6);
  EXPECT_NEAR(R.E_linear / p.E, 1.0, 1e-6);
  EXPECT_NEAR(R.nu_linear, 0.25, 1e-6);
  EXPECT_FALSE(R.volumetric_reversal);
}

TEST(LoopMartin, NoLateralLeavesCrackStressesUndefined) {
  Synth p = martin_synth();
  p.lateral = false;
  const MartinRegions R = martin_regions(synth(p));
  EXPECT_TRUE(std::isnan(R.crack_initiation_stress));
  EXPECT_TRUE(std::isnan(R.crack_damage_stress));
  EXPECT_NEAR(R.closure_stress / 1e6, 14.45, 3.0);
}

TEST(LoopMartin, GggHasAClosureRegion) {
  NEED_SHARED_DATA();
  const MartinRegions R = martin_regions(read_shared_dataset(data / "ggg-granite" / "uniGGG57d.csv"));
  EXPECT_GT(R.closure_stress / 1e6, 10.0);
  EXPECT_LT(R.closure_stress / 1e6, 90.0);
  EXPECT_LT(R.initial_modulus, 8e9);  // about 4 GPa at the start (SOURCES.md)
  EXPECT_GT(R.max_modulus, 30e9);     // about 37 GPa at 90-100 MPa
  EXPECT_FALSE(R.has_post_peak);      // one load-unload cycle, no failure
  EXPECT_FALSE(R.volumetric_reversal);
}

// --- the error metric
// --------------------------------------------------------------------------------

TEST(LoopError, IdenticalCurvesGiveZero) {
  const MeasuredCurve m = synth(martin_synth());
  const CurveError e = curve_error(m, to_samples(m));
  EXPECT_EQ(e.levels.size(), 40u);
  EXPECT_NEAR(e.levels.front(), 5e6, 1e-6);
  EXPECT_NEAR(e.levels.back(), 95e6, 1e-6);
  EXPECT_EQ(e.error_pct, 0.0);
  EXPECT_EQ(e.peak_error_pct, 0.0);
  EXPECT_TRUE(e.has_post_peak);
  EXPECT_EQ(e.post_peak_rms_pct, 0.0);
}

TEST(LoopError, AxialOffsetGivesTheExpectedError) {
  const MeasuredCurve m = synth(martin_synth());
  MeasuredCurve s = m;
  const double d = 2e-4;
  for (auto& e : s.axial_strain) e += d;
  const CurveError e = curve_error(m, s);
  const double ep = m.axial_strain[m.peak_index()];
  for (double r : e.axial_residual) EXPECT_NEAR(r, d, 1e-12);
  EXPECT_NEAR(e.axial_rms_pct, 100.0 * d / ep, 1e-9);
  EXPECT_NEAR(e.lateral_rms_pct, 0.0, 1e-12);
  EXPECT_NEAR(e.error_pct, 100.0 * d / ep / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(e.peak_error_pct, 0.0, 1e-12);
  // Without lateral strain in the measured curve the error is the axial term alone.
  MeasuredCurve m2 = m;
  m2.has_lateral = false;
  const CurveError e2 = curve_error(m2, s);
  EXPECT_FALSE(e2.has_lateral);
  EXPECT_NEAR(e2.error_pct, 100.0 * d / ep, 1e-9);
}

TEST(LoopError, PeakErrorSignAndValue) {
  const MeasuredCurve m = synth(Synth{});
  MeasuredCurve strong = m, weak = m;
  for (auto& s : strong.stress_Pa) s *= 1.10;
  for (auto& s : weak.stress_Pa) s *= 0.90;
  EXPECT_NEAR(curve_error(m, strong).peak_error_pct, 10.0, 1e-9);
  const CurveError e = curve_error(m, weak);
  EXPECT_NEAR(e.peak_error_pct, -10.0, 1e-9);
  // Levels above 90 % of the measured peak are beyond the simulated peak: 5 + 90 k / 39 > 90 for
  // k = 37, 38, 39.
  EXPECT_EQ(e.levels_skipped, 3);
  EXPECT_EQ(e.levels.size(), 37u);
  // The weaker curve reaches each level at 1/0.9 of the strain: residual = sigma / E (1/0.9 - 1).
  EXPECT_NEAR(e.axial_residual.front(), e.levels.front() / 20e9 * (1.0 / 0.9 - 1.0), 1e-12);
}

TEST(LoopError, UnloadedRecordBoundsThePeakFromBelow) {
  // A record that unloads without failing (like GGG's cycle): its maximum is a lower bound on the
  // strength, so only a simulated peak below it is an error.
  Synth p;
  p.post_peak = false;
  MeasuredCurve m = synth(p);
  EXPECT_FALSE(unloaded_without_failure(m));  // ends at its maximum: nothing known after it
  const double ea = m.axial_strain.back(), el = m.lateral_strain.back();
  for (int i = 1; i <= 50; ++i) {  // unloading: stress and strain fall together
    m.stress_Pa.push_back(p.peak * (1.0 - i / 50.0));
    m.axial_strain.push_back(ea * (1.0 - 0.5 * i / 50.0));
    m.lateral_strain.push_back(el * (1.0 - 0.5 * i / 50.0));
    m.line.push_back(static_cast<int>(m.stress_Pa.size()));
  }
  EXPECT_TRUE(unloaded_without_failure(m));
  EXPECT_FALSE(unloaded_without_failure(synth(Synth{})));  // a post-peak drop is a failure
  MeasuredCurve strong = synth(Synth{}), weak = strong;
  for (auto& s : strong.stress_Pa) s *= 1.10;
  for (auto& s : weak.stress_Pa) s *= 0.90;
  const CurveError es = curve_error(m, strong), ew = curve_error(m, weak);
  EXPECT_TRUE(es.peak_is_lower_bound);
  EXPECT_EQ(es.peak_error_pct, 0.0);
  EXPECT_NEAR(ew.peak_error_pct, -10.0, 1e-9);
  EXPECT_FALSE(curve_error(synth(Synth{}), strong).peak_is_lower_bound);
}

// --- the diagnosis -------------------------------------------------------------------------------

ResidualDiagnosis diagnose_pair(const MeasuredCurve& m, const MeasuredCurve& s) {
  const MartinRegions R = martin_regions(m);
  return diagnose(m, R, curve_error(m, s));
}

TEST(LoopDiagnose, ClosureAgainstLinearModel) {
  Synth meas;
  meas.closure_c = 5e-4;
  Synth sim;  // the same rock without closure
  const ResidualDiagnosis d = diagnose_pair(synth(meas), synth(sim));
  ASSERT_FALSE(d.ranking.empty());
  EXPECT_EQ(d.ranking[0].effect, "initial_crack_closure") << d.ranking[0].reason;
  EXPECT_GT(d.ranking[0].score, 0.5);
  EXPECT_GT(d.ranking[0].score, 2.0 * d.ranking[1].score);
  EXPECT_TRUE(d.significant);
  EXPECT_EQ(d.component, "axial");
  EXPECT_EQ(d.region, "closure");
  EXPECT_LT(d.axial_H, 0.0);
  EXPECT_NE(d.shape.find("axial strain too small at low stress"), std::string::npos) << d.shape;
}

TEST(LoopDiagnose, UniformlySofterRankedAsDamage) {
  Synth meas;
  meas.E = 16e9;  // the rock uniformly softer than the model
  Synth sim;
  const ResidualDiagnosis d = diagnose_pair(synth(meas), synth(sim));
  EXPECT_EQ(d.ranking[0].effect, "pre_existing_random_damage") << d.ranking[0].reason;
  EXPECT_GT(d.ranking[0].score, 0.5);
  EXPECT_LT(d.axial_L, 0.0);
  EXPECT_NE(d.shape.find("in proportion to stress throughout"), std::string::npos) << d.shape;
  // The opposite (model softer) is not damage.
  const ResidualDiagnosis r = diagnose_pair(synth(sim), synth(meas));
  EXPECT_EQ(r.ranking[0].effect, "model_too_compliant") << r.ranking[0].reason;
}

TEST(LoopDiagnose, IdenticalCurvesGiveNone) {
  const MeasuredCurve m = synth(martin_synth());
  const ResidualDiagnosis d = diagnose_pair(m, m);
  EXPECT_FALSE(d.significant);
  EXPECT_EQ(d.ranking[0].effect, "none");
  EXPECT_EQ(d.region, "none");
  // A residual below the threshold (error 1 %, |peak error| 2 %) is still "none".
  MeasuredCurve s = m;
  for (auto& e : s.axial_strain) e *= 1.005;
  const ResidualDiagnosis d2 = diagnose_pair(m, s);
  EXPECT_FALSE(d2.significant);
  EXPECT_EQ(d2.ranking[0].effect, "none");
}

TEST(LoopDiagnose, HigherSimulatedPeakWithTheSameElasticPartIsRate) {
  Synth p;
  p.axial_b = 1e-19;
  p.axial_from = 50e6;
  p.peak = 80e6;
  Synth q = p;
  q.peak = 86.4e6;  // the same curve, continued 8 % higher
  const ResidualDiagnosis d = diagnose_pair(synth(p), synth(q));
  EXPECT_EQ(d.ranking[0].effect, "loading_rate") << d.ranking[0].reason;
  EXPECT_EQ(d.region, "peak strength");
}

TEST(LoopDiagnose, StrongerWithLessLateralExpansionIsFriction) {
  Synth meas;
  meas.lat_a = 1e-19;
  meas.lat_from = 50e6;
  Synth sim = meas;
  sim.lat_a = 4e-19;  // the frictionless model expands more near peak...
  sim.peak = 88e6;    // ...and is weaker
  const ResidualDiagnosis d = diagnose_pair(synth(meas), synth(sim));
  EXPECT_EQ(d.ranking[0].effect, "platen_end_friction") << d.ranking[0].reason;
  EXPECT_EQ(d.component, "lateral");
}

TEST(LoopReport, FilledFromAMeasuredFile) {
  const fs::path p = write_temp("report.csv", [] {
    std::string t = "axial_strain,lateral_strain,axial_stress_MPa\n";
    const MeasuredCurve c = synth(martin_synth());
    for (std::size_t i = 0; i < c.size(); ++i)
      t += std::to_string(c.axial_strain[i]) + "," + std::to_string(c.lateral_strain[i]) + "," +
           std::to_string(c.stress_Pa[i] / 1e6) + "\n";
    return t;
  }());
  const MeasuredCurve m = read_measured_csv(p);
  const LoopReport r = loop_report(m, to_samples(synth(Synth{})));
  EXPECT_EQ(r.columns.size(), 3u);
  EXPECT_GT(r.error_before_pct, 1.0);
  EXPECT_EQ(r.ranking.front().effect, "initial_crack_closure");
  EXPECT_FALSE(r.residual_signature.empty());
  EXPECT_NEAR(r.regions.crack_damage_stress / 1e6, 80.0, 2.0);
  fs::remove(p);
}

// --- key-value targets ---------------------------------------------------------------------------

TEST(LoopTargets, MeanRelativeError) {
  const std::vector<Sample> s = to_samples(synth(Synth{}));
  const Metrics m = analyze(s);
  KeyTargets t;
  t.peak_stress = 1.25 * m.peak_stress;  // simulated 20 % below
  t.youngs_modulus = m.youngs_modulus;   // exact
  const TargetError e = target_error(t, s);
  ASSERT_EQ(e.terms.size(), 2u);
  EXPECT_EQ(e.terms[0].key, "peak_strength");
  EXPECT_NEAR(e.terms[0].relative_error_pct, -20.0, 1e-9);
  EXPECT_NEAR(e.terms[1].relative_error_pct, 0.0, 1e-9);
  EXPECT_NEAR(e.mean_relative_error_pct, 10.0, 1e-9);
  // A closure strain target against a model without closure: 100 % off.
  KeyTargets c;
  c.closure_strain = 0.172e-2;
  EXPECT_NEAR(target_error(c, s).mean_relative_error_pct, 100.0, 1e-6);
}

// What is no loading curve is refused with the reason (it used to be read, and compared with
// "error 0.00 %"); the committed measured curves pass without a unit warning.
TEST(MeasuredCurve, DegenerateCurvesAreRefusedWithTheirReason) {
  const fs::path d = fs::temp_directory_path() / ("bpm2d_degenerate_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const auto curve = [&](const std::string& name, const std::string& rows) {
    std::ofstream(d / name) << "axial_strain,lateral_strain,axial_stress_MPa\n" << rows;
    return d / name;
  };
  const struct {
    const char* name;
    const char* rows;
    const char* message;
  } cases[] = {
      {"zero.csv", "0,0,0\n0.001,0,0\n0.002,0,0\n0.003,0,0\n0.004,0,0\n0.005,0,0\n",
       "no positive axial stress"},
      {"negative.csv", "0,0,-1\n0.001,0,-2\n0.002,0,-3\n0.003,0,-4\n0.004,0,-5\n0.005,0,-6\n",
       "no positive axial stress"},
      {"flat.csv", "0,0,5\n0.001,0,5\n0.002,0,5\n0.003,0,5\n0.004,0,5\n0.005,0,5\n", "the loading branch"},
      {"unloading.csv", "0,0,50\n0.001,0,40\n0.002,0,30\n0.003,0,20\n0.004,0,10\n0.005,0,5\n",
       "the loading branch"},
      {"nostrain.csv", "0,0,1\n0,0,2\n0,0,3\n0,0,4\n0,0,5\n0,0,6\n", "the axial strain does not grow"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of([&] { read_measured_csv(curve(c.name, c.rows)); });
    EXPECT_NE(e.find(c.message), std::string::npos) << c.name << ": " << e;
    EXPECT_NE(e.find(c.name), std::string::npos) << e;  // the file, and its line
  }
  // Likely unit mistakes are read, with a warning: stress in Pa under an MPa header, strain in
  // percent under a fraction header, lateral expansion positive.
  const MeasuredCurve pa = read_measured_csv(curve("pa.csv",
                                                   "0,0,0\n0.001,-0.0003,2e7\n0.002,-0.0006,4e7\n0.003,-0."
                                                   "001,6e7\n0.004,-0.0015,8e7\n0.005,-0.002,5e7\n"));
  EXPECT_TRUE(has_note(pa, "is the stress column in Pa or kPa?"));
  const MeasuredCurve pct = read_measured_csv(
      curve("pct.csv", "0,0,0\n0.1,-0.03,20\n0.2,-0.06,40\n0.3,-0.1,60\n0.4,-0.15,80\n0.5,-0.2,50\n"));
  EXPECT_TRUE(has_note(pct, "is the column in percent?"));
  const MeasuredCurve sign = read_measured_csv(
      curve("sign.csv",
            "0,0,0\n0.001,0.0003,20\n0.002,0.0006,40\n0.003,0.001,60\n0.004,0.0015,80\n0.005,0.002,50\n"));
  EXPECT_TRUE(has_note(sign, "is its sign convention the other one?"));
  fs::remove_all(d);
}

TEST(LoopSharedData, EveryStressStrainCurveReadsWithoutAUnitWarning) {
  NEED_SHARED_DATA();
  int read = 0;
  for (const auto& e : fs::recursive_directory_iterator(data)) {
    const std::string n = e.path().filename().string();
    const bool curve = n.find("stress_strain") != std::string::npos || n == "uniGGG57d.csv" ||
                       n == "Mancos_Unconf100_PL7_derived_SI.csv";
    if (!curve) continue;
    const MeasuredCurve c = read_shared_dataset(e.path());
    for (const auto& note : c.notes) EXPECT_EQ(note.find("warning:"), std::string::npos) << n << ": " << note;
    ++read;
  }
  EXPECT_EQ(read, 8);
}

}  // namespace
}  // namespace bpm2d
