// Small helpers shared by the physics tests.
#pragma once

#include <gtest/gtest.h>

#include "core/settings.h"
#include "core/world.h"

namespace bpm2d::test {

/// An 8 x 16 mm box of Rmin 0.25 mm particles: about 300 particles, genesis in well under a second.
inline SpecimenSettings small_box() {
  SpecimenSettings g;
  g.width = 8e-3;
  g.height = 16e-3;
  g.rmin = 0.25e-3;
  return g;
}

/// Radius of the disks of the two-particle checks.
constexpr double kPairR = 0.5e-3;

/// A material with moduli 10 GPa, stiffness ratios 2.5 and the given bond strengths (no spread).
inline MaterialSettings test_material(double sigma_c, double tau_c) {
  MaterialSettings m;
  m.Ec = 10e9;
  m.pb_Ec = 10e9;
  m.kn_ks = 2.5;
  m.pb_kn_ks = 2.5;
  m.pb_tensile = {sigma_c, 0.0};
  m.pb_shear = {tau_c, 0.0};
  return m;
}

/// Two equal disks of radius kPairR along x, `gap` apart, bonded; undamped, one thread.
inline World bonded_pair(const MaterialSettings& m, double gap = 0.0) {
  World w;
  SolverSettings st;
  st.damping = 0.0;
  st.threads = 1;
  w.add_material(m);
  w.set_step_settings(st);
  w.add_particle(Vec2(0, 0), kPairR, 0);
  w.add_particle(Vec2(2 * kPairR + gap, 0), kPairR, 0);
  EXPECT_EQ(w.install_bonds(0.1, 1), 1u);
  w.update_dt();
  return w;
}

}  // namespace bpm2d::test
