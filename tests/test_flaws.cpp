// Pre-existing flaws (core/flaws.h): the gap law on one pair in closed form, how flaws are drawn,
// and the closure they give a specimen under load.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/flaws.h"
#include "core/genesis.h"
#include "core/linear_contact.h"
#include "lab/platen_test.h"
#include "test_support.h"

namespace bpm2d {
namespace {

PairKinematics pair_at(double overlap) {
  return pair_kinematics(Vec2(0, 0), Vec2(2e-3 - overlap, 0), 1e-3, 1e-3, Vec2(0, 0), Vec2(0, 1e-2), 0, 0,
                         1e-6);
}

TEST(GapContact, CarriesNothingUntilClosedThenKnTimesOverlapBeyondTheGap) {
  LinearContact c{1e10, 4e9, 0.5};
  c.gap = 3e-6;
  double fs = 5.0, fn = 1.0;
  // Overlapping, but by less than the gap: an open crack, no force, shear memory cleared.
  PairForce f = linear_contact(c, fs, pair_at(2e-6), fn);
  EXPECT_EQ(f.force_b.norm(), 0.0);
  EXPECT_EQ(fn, 0.0);
  EXPECT_EQ(fs, 0.0);
  // Closed by 1 um beyond the gap: Fn = kn (U - g).
  f = linear_contact(c, fs, pair_at(4e-6), fn);
  EXPECT_NEAR(fn, 1e10 * 1e-6, 1e-6);
  EXPECT_NEAR(f.force_b.x(), 1e10 * 1e-6, 1e-3);
  // Coulomb limit on the closed part only.
  for (int i = 0; i < 200; ++i) linear_contact(c, fs, pair_at(4e-6), fn);
  EXPECT_NEAR(std::fabs(fs), 0.5 * 1e10 * 1e-6, 1e-6);
}

struct Specimen {
  World w;
  Specimen(std::uint64_t seed = 5) {
    SolverSettings st;
    st.threads = 1;
    generate_specimen(w, test::small_box(), MaterialSettings{}, st, WallSettings{}, seed);
  }
};

TEST(Flaws, OpenFractionAndDamageTakeTheirShareOfBondsDeterministically) {
  Specimen a, b;
  const std::size_t bonds = a.w.bonds.count_intact();
  FlawSettings f;
  f.open_fraction = 0.2;
  f.aperture_max = 2e-6;
  f.damage_fraction = 0.1;
  const FlawReport ra = apply_flaws(a.w, f, 9);
  const FlawReport rb = apply_flaws(b.w, f, 9);
  EXPECT_EQ(ra.eligible, bonds);  // no clumps: every bond is eligible
  EXPECT_EQ(ra.open, static_cast<std::size_t>(std::llround(0.2 * bonds)));
  EXPECT_EQ(ra.damaged, static_cast<std::size_t>(std::llround(0.1 * bonds)));
  EXPECT_EQ(a.w.bonds.count_intact(), bonds - ra.open - ra.damaged);
  EXPECT_EQ(a.w.bonds.intact, b.w.bonds.intact);  // same seed, same flaws
  EXPECT_EQ(rb.open, ra.open);
  EXPECT_EQ(rb.damaged, ra.damaged);
  EXPECT_TRUE(a.w.cracks.empty());  // flaws are not cracks
  // Apertures uniform in [0, max]: mean near max / 2; every open pair's gap exceeds its overlap.
  EXPECT_NEAR(ra.mean_aperture, 1e-6, 0.25e-6);
  std::size_t gapped = 0;
  for (std::size_t k = 0; k < a.w.bonds.size(); ++k) {
    if (a.w.bonds.contact[k].gap == 0.0) continue;
    ++gapped;
    const Vec2 d = a.w.p.x[a.w.bonds.b[k]] - a.w.p.x[a.w.bonds.a[k]];
    const double overlap = a.w.p.r[a.w.bonds.a[k]] + a.w.p.r[a.w.bonds.b[k]] - d.norm();
    EXPECT_GE(a.w.bonds.contact[k].gap, overlap);
    EXPECT_FALSE(a.w.bonds.intact[k]);
  }
  EXPECT_EQ(gapped, ra.open);
  Specimen c;
  apply_flaws(c.w, f, 10);
  EXPECT_NE(a.w.bonds.intact, c.w.bonds.intact);  // another seed, other flaws
}

TEST(Flaws, ConcentrationAlignsTheCrackNormals) {
  // Mean |cos| between the open pairs' centre lines and the preferred normal (the loading axis):
  // 2 / pi for an isotropic draw; near 1 with a high concentration.
  auto mean_cos = [](double concentration) {
    Specimen s;
    FlawSettings f;
    f.open_fraction = 0.1;
    f.concentration = concentration;
    apply_flaws(s.w, f, 3);
    double sum = 0;
    int n = 0;
    for (std::size_t k = 0; k < s.w.bonds.size(); ++k)
      if (s.w.bonds.contact[k].gap > 0.0) {
        const Vec2 d = s.w.p.x[s.w.bonds.b[k]] - s.w.p.x[s.w.bonds.a[k]];
        sum += std::fabs(d.y()) / d.norm();
        ++n;
      }
    return sum / n;
  };
  EXPECT_NEAR(mean_cos(0.0), 2.0 / 3.14159265, 0.08);
  EXPECT_GT(mean_cos(8.0), 0.9);
}

TEST(Flaws, RefusesImpossibleFractions) {
  Specimen s;
  FlawSettings f;
  f.open_fraction = 0.6;
  f.damage_fraction = 0.5;
  EXPECT_THROW(apply_flaws(s.w, f, 1), std::invalid_argument);
  f.open_fraction = -0.1;
  f.damage_fraction = 0.0;
  EXPECT_THROW(apply_flaws(s.w, f, 1), std::invalid_argument);
}

TEST(Flaws, BridgedCracksKeepTheirBondSoftenedInTheNormalDirectionOnly) {
  Specimen plain, bridged;
  FlawSettings f;
  f.open_fraction = 0.25;
  f.aperture_max = 2e-6;
  f.bridged_normal_ratio = 0.05;
  const std::size_t bonds = plain.w.bonds.count_intact();
  const FlawReport r = apply_flaws(bridged.w, f, 4);
  EXPECT_EQ(r.open, static_cast<std::size_t>(std::llround(0.25 * bonds)));
  EXPECT_EQ(bridged.w.bonds.count_intact(), bonds);  // no bond lost
  std::size_t softened = 0;
  for (std::size_t k = 0; k < bonds; ++k) {
    const ParallelBond &a = plain.w.bonds.law[k], &b = bridged.w.bonds.law[k];
    EXPECT_EQ(b.ks, a.ks);
    EXPECT_EQ(b.sigma_c, a.sigma_c);
    EXPECT_EQ(b.tau_c, a.tau_c);
    if (b.kn != a.kn) {
      ++softened;
      EXPECT_DOUBLE_EQ(b.kn, 0.05 * a.kn);
      EXPECT_GT(bridged.w.bonds.contact[k].gap, 0.0);  // the contact still waits for closure
    }
  }
  EXPECT_EQ(softened, r.open);
  f.bridged_normal_ratio = 1.5;
  EXPECT_THROW(apply_flaws(plain.w, f, 4), std::invalid_argument);
}

/// Tangent modulus (stress over strain increments) between two stress fractions of the peak.
double tangent(const std::vector<Sample>& s, double lo, double hi) {
  double peak = 0;
  for (const auto& x : s) peak = std::max(peak, x.axial_stress);
  const Sample *a = nullptr, *b = nullptr;
  for (const auto& x : s) {
    if (!a && x.axial_stress >= lo * peak) a = &x;
    if (!b && x.axial_stress >= hi * peak) b = &x;
  }
  return (b->axial_stress - a->axial_stress) / (b->axial_strain - a->axial_strain);
}

TEST(Flaws, OpenCracksGiveTheClosureCurvatureUnderLoad) {
  // Without flaws the loading curve is near linear; with open cracks whose apertures are about
  // the elastic strain at mid-peak times a particle diameter, the specimen starts soft and
  // stiffens as they close (Martin's region I), the concave-up start the lab curves show.
  auto run = [](bool flaws) {
    Specimen s(8);
    if (flaws) {
      FlawSettings f;
      f.open_fraction = 0.3;
      f.aperture_max = 2e-6;
      apply_flaws(s.w, f, 8);
    }
    TestSettings load;
    return run_platen_test(s.w, load).series;
  };
  const auto plain = run(false), open = run(true);
  const double plain_ratio = tangent(plain, 0.05, 0.15) / tangent(plain, 0.3, 0.5);
  const double open_ratio = tangent(open, 0.05, 0.15) / tangent(open, 0.3, 0.5);
  EXPECT_GT(plain_ratio, 0.85);
  EXPECT_LT(open_ratio, 0.7 * plain_ratio);
  std::printf("tangent ratio (5-15 %% of peak over 30-50 %%): plain %.3f, open cracks %.3f\n", plain_ratio,
              open_ratio);
}

TEST(Flaws, BridgedCracksWidenTheSpecimenLessAndKeepItsStrength) {
  // The same open cracks, unbridged and bridged: the bridged ones (stiff in shear, compliant in
  // normal) give a smaller apparent Poisson's ratio at low stress, and the specimen keeps more of
  // its strength since no bond is lost.
  struct Out {
    double nu, peak;
  };
  auto run = [](double ratio) {
    Specimen s(8);
    FlawSettings f;
    f.open_fraction = 0.5;
    f.aperture_max = 2e-6;
    f.normal_deg = 45;
    f.concentration = 8;
    f.bridged_normal_ratio = ratio;
    apply_flaws(s.w, f, 8);
    TestSettings load;
    const auto ser = run_platen_test(s.w, load).series;
    double peak = 0;
    for (const auto& x : ser) peak = std::max(peak, x.axial_stress);
    const Sample* at = nullptr;
    for (const auto& x : ser)
      if (!at && x.axial_stress >= 0.15 * peak) at = &x;
    return Out{-at->lateral_strain / at->axial_strain, peak};
  };
  const Out open = run(0.0), bridged = run(0.01);
  std::printf("apparent Poisson's ratio at 15 %% of peak: open %.3f, bridged %.3f; peak %.2f, %.2f MPa\n",
              open.nu, bridged.nu, open.peak / 1e6, bridged.peak / 1e6);
  EXPECT_LT(bridged.nu, open.nu - 0.05);
  EXPECT_GT(bridged.peak, 1.3 * open.peak);
}

}  // namespace
}  // namespace bpm2d
