// The Brazilian disk, elastic: the average stress in a measurement circle at the disk's centre
// against the closed form of a disk under two diametral point loads (Frocht; Hondros), averaged
// over the same circle: sigma_xx = 2F / (pi D t) and sigma_yy = -6F / (pi D t) at the centre.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "app/run.h"
#include "core/world.h"
#include "lab/measurement.h"
#include "lab/platen_test.h"

namespace bpm2d {
namespace {

/// The point-load solution (load P per unit thickness along y, disk radius R, compression
/// negative) averaged over the circle of radius rho at the centre, on a polar grid.
PlaneStress point_load_average(double P, double R, double rho) {
  PlaneStress s;
  const int nr = 200, nt = 400;
  double area = 0.0;
  for (int i = 0; i < nr; ++i) {
    const double r = (i + 0.5) * rho / nr;
    for (int j = 0; j < nt; ++j) {
      const double t = (j + 0.5) * 2.0 * std::numbers::pi / nt;
      const double x = r * std::cos(t), y = r * std::sin(t);
      const double r1 = x * x + (R - y) * (R - y), r2 = x * x + (R + y) * (R + y);  // squared distances
      const double c = 2.0 * P / std::numbers::pi;
      const double sxx = -c * (x * x * (R - y) / (r1 * r1) + x * x * (R + y) / (r2 * r2) - 0.5 / R);
      const double syy =
          -c * ((R - y) * (R - y) * (R - y) / (r1 * r1) + (R + y) * (R + y) * (R + y) / (r2 * r2) - 0.5 / R);
      const double dA = r;  // r dr dtheta, the constant factors cancel
      s.xx += sxx * dA, s.yy += syy * dA, area += dA;
    }
  }
  s.xx /= area, s.yy /= area;
  return s;
}

/// The biotite disk (50 mm, paper Table 2) of this seed, with bonds too strong to break, loaded
/// to a nominal 2F / (pi D t) of 1 MPa: elastic throughout. Its centre and radius from its particles.
struct ElasticDisk {
  World w;
  Vec2 centre;
  double R = 0.0, nominal = 0.0;
  explicit ElasticDisk(std::uint64_t seed, double arc_deg = 0.0) {
    Scenario s = builtin_scenario("biotite_brazilian");
    s.seed = seed;
    s.test.loading_arc_deg = arc_deg;
    s.test.platen_velocity = 0.02;  // elastic: the closed forms hold at the faster loading
    s.material.pb_tensile = {1e12, 0.0};
    s.material.pb_shear = {1e12, 0.0};
    s.solver.threads = 2;
    build_specimen(w, s);
    run_platen_test(w, s.test, [&](const World&, const Sample& smp) {
      nominal = smp.axial_stress;
      return smp.axial_stress < 1e6;
    });
    Vec2 lo(1e9, 1e9), hi(-1e9, -1e9);
    for (std::size_t i = 0; i < w.p.size(); ++i) {
      lo = lo.cwiseMin(w.p.x[i] - Vec2(w.p.r[i], w.p.r[i]));
      hi = hi.cwiseMax(w.p.x[i] + Vec2(w.p.r[i], w.p.r[i]));
    }
    centre = 0.5 * (lo + hi);
    R = 0.25 * ((hi - lo).x() + (hi - lo).y());
  }
  double P() const { return nominal * std::numbers::pi * R; }  // load per unit thickness
};

TEST(Brazilian, TheWholeDiskCarriesTheMeanStressOfItsLoads) {
  // Equilibrium, whatever the packing: the pairs' sum of f (x) l over the whole disk is the loads'
  // moment, -2 P R along the load, 0 across it, so the mean stress over the disk is -2P / (pi R)
  // (twice the nominal, compressive) and 0. The pairs use centre-to-centre branch vectors and the
  // platens touch rim particles a radius outside their centres: about r / R = 2 % apart.
  const ElasticDisk d(1);
  ASSERT_GE(d.nominal, 1e6);
  ASSERT_EQ(d.w.cracks.size(), 0u);
  const double big = 1.5 * d.R;  // every pair; the mean over the disk's area
  const PlaneStress m = measurement_circle_stress(d.w, d.centre, big);
  const double scale = big * big / (d.R * d.R);
  std::printf(
      "whole disk (%zu particles, %d pairs): sigma_xx %.4g MPa, sigma_yy %.4g MPa (closed form 0 and %.4g)\n",
      d.w.p.size(), m.pairs, m.xx * scale / 1e6, m.yy * scale / 1e6, -2.0 * d.nominal / 1e6);
  EXPECT_NEAR(m.yy * scale / (-2.0 * d.nominal), 1.0, 0.03);
  EXPECT_LT(std::fabs(m.xx * scale), 0.03 * 2.0 * d.nominal);
}

TEST(Brazilian, LoadingArcsMeasureTheLoadTheDiskCarries) {
  // The same equilibrium with the load entering through held rim particles over 20 deg arcs: the
  // forces the disk exerts on the held particles, times their positions, are the disk's pairs' sum
  // of f (x) l (its mean stress times its area). The held particles keep their prescribed motion:
  // nothing across the axis, no spin, so the disk cannot drift. Their centres lie a particle
  // inside the rim, so the mean stress is below the nominal's -2P / (pi R) by about r / R.
  const ElasticDisk d(1, 20.0);
  ASSERT_GE(d.nominal, 1e6);
  ASSERT_EQ(d.w.cracks.size(), 0u);
  const double big = 1.5 * d.R;
  const PlaneStress m = measurement_circle_stress(d.w, d.centre, big);
  const double area = std::numbers::pi * big * big;
  double exx = 0.0, eyy = 0.0;
  int held = 0;
  for (std::size_t i = 0; i < d.w.p.size(); ++i)
    if (d.w.p.fixed[i] == 7) {
      ++held;
      exx -= d.w.p.f[i].x() * (d.w.p.x[i] - d.centre).x() / area;
      eyy -= d.w.p.f[i].y() * (d.w.p.x[i] - d.centre).y() / area;
      EXPECT_EQ(d.w.p.v[i].x(), 0.0);
      EXPECT_EQ(d.w.p.w[i], 0.0);
    }
  std::printf(
      "arcs of 20 deg, %d held particles: sigma_xx %.4g MPa, sigma_yy %.4g MPa; from the arcs' forces %.4g "
      "and %.4g; nominal -2P / (pi R) %.4g\n",
      held, m.xx / 1e6, m.yy / 1e6, exx / 1e6, eyy / 1e6, -2.0 * d.nominal / 1e6 * d.R * d.R / (big * big));
  EXPECT_GE(held, 4);
  EXPECT_NEAR(m.yy / eyy, 1.0, 0.01);
  EXPECT_LT(std::fabs(m.xx - exx), 0.01 * std::fabs(eyy));
  EXPECT_NEAR(m.yy / (-2.0 * d.nominal * d.R * d.R / (big * big)), 1.0, 0.06);
}

TEST(Brazilian, TheScenariosDiskSplitsThroughItsCentre) {
  // biotite_brazilian as shipped (25 deg arcs, seed 1) fails by a crack along the loaded diameter,
  // where flat platens (arc 0) fail it at a support.
  for (const double arc : {25.0, 0.0}) {
    Scenario s = builtin_scenario("biotite_brazilian");
    s.solver.threads = 2;
    s.test.loading_arc_deg = arc;
    World w;
    build_specimen(w, s);
    const PlatenTestResult r = run_platen_test(w, s.test, SampleObserver{});
    std::printf(
        "arc %g deg: %.2f MPa, %lld cracks after the peak, %.0f %% in the band, by third %lld / %lld / "
        "%lld\n",
        arc, r.tensile_strength / 1e6, static_cast<long long>(r.split.cracks), 100.0 * r.split.band_fraction,
        static_cast<long long>(r.split.band_bottom), static_cast<long long>(r.split.band_centre),
        static_cast<long long>(r.split.band_top));
    EXPECT_EQ(r.stop_reason, "post-peak");
    EXPECT_EQ(r.split.through_centre, arc > 0.0) << arc;
  }
}

TEST(Brazilian, SplitVerdictNeedsACrackAlongTheWholeLoadedDiameter) {
  // A disk of diameter 60 at the origin; the band is |x| <= 10, the thirds split y at -10 and 10.
  auto crack = [](std::int64_t step, double x, double y) {
    CrackEvent c;
    c.step = step;
    c.position = Vec2(x, y);
    return c;
  };
  std::vector<CrackEvent> log;
  for (int k = -5; k <= 5; ++k) log.push_back(crack(10 + k + 5, 2.0, 5.0 * k));  // a split, y from -25 to 25
  log.push_back(crack(5, 25.0, 0.0));  // before the peak: not counted
  BrazilianSplit s = brazilian_split(log, 9, Vec2(0, 0), 60.0);
  EXPECT_EQ(s.cracks, 11);
  EXPECT_DOUBLE_EQ(s.band_fraction, 1.0);
  EXPECT_EQ(s.band_bottom, 3);  // y = -25, -20, -15
  EXPECT_EQ(s.band_centre, 5);  // y = -10 ... 10
  EXPECT_EQ(s.band_top, 3);
  EXPECT_TRUE(s.through_centre);
  // Crushed at the top support: the band holds them, but the lower thirds hold none.
  std::vector<CrackEvent> crushed;
  for (int k = 0; k < 8; ++k) crushed.push_back(crack(20 + k, 1.0 * k - 4.0, 24.0 + 0.5 * k));
  s = brazilian_split(crushed, 0, Vec2(0, 0), 60.0);
  EXPECT_EQ(s.band_top, 8);
  EXPECT_FALSE(s.through_centre);
  // Cracks along the diameter but most of them off the band: no split either.
  std::vector<CrackEvent> wide = log;
  for (int k = 0; k < 12; ++k) wide.push_back(crack(30 + k, 15.0 + k, 0.0));
  s = brazilian_split(wide, 9, Vec2(0, 0), 60.0);
  EXPECT_LT(s.band_fraction, 0.5);
  EXPECT_FALSE(s.through_centre);
  EXPECT_FALSE(brazilian_split({}, 0, Vec2(0, 0), 60.0).through_centre);
}

TEST(Brazilian, ElasticDisksHaveTheCentreStressOfTwoPointLoads) {
  // A measurement circle of 0.2 and 0.3 R at the centre, four disks (seeds 1-4), against the
  // point-load solution averaged over the same circle. One disk's circle holds 140 to 320 pairs and
  // scatters by about 13 % from disk to disk; the four disks' mean must be within 10 %.
  double xx[2] = {0, 0}, yy[2] = {0, 0};
  const double radii[2] = {0.2, 0.3};
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const ElasticDisk d(seed);
    ASSERT_EQ(d.w.cracks.size(), 0u);
    for (int k = 0; k < 2; ++k) {
      const PlaneStress m = measurement_circle_stress(d.w, d.centre, radii[k] * d.R);
      const PlaneStress e = point_load_average(d.P(), d.R, radii[k] * d.R);
      std::printf(
          "seed %d, circle %.1f R (%d pairs): sigma_xx / closed form %.3f, sigma_yy / closed form %.3f\n",
          static_cast<int>(seed), radii[k], m.pairs, m.xx / e.xx, m.yy / e.yy);
      xx[k] += 0.25 * m.xx / e.xx;
      yy[k] += 0.25 * m.yy / e.yy;
    }
  }
  for (int k = 0; k < 2; ++k) {
    std::printf("circle %.1f R, mean of 4 disks: sigma_xx / closed form %.3f, sigma_yy / closed form %.3f\n",
                radii[k], xx[k], yy[k]);
    EXPECT_NEAR(xx[k], 1.0, 0.10) << radii[k];
    EXPECT_NEAR(yy[k], 1.0, 0.10) << radii[k];
  }
}

}  // namespace
}  // namespace bpm2d
