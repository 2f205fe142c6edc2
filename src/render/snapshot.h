// What one frame needs, copied out of the simulation at a capture point.
// The renderer reads only this plain struct, never the live World (DESIGN.md: render reads a const
// snapshot). Lengths in metres, forces in newtons (per metre of thickness), stresses in pascals.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/kinds.h"

namespace bpm2d {

// CrackMode and ContactKind live in core/kinds.h (shared with the simulation's crack log).

struct SnapshotParticle {
  float x = 0, y = 0, r = 0;
  std::int32_t clump = -1;     ///< clump id, -1 unclumped
  std::int32_t layer = -1;     ///< joint layer index between planes, -1 none
  std::int32_t fragment = -1;  ///< bonded cluster id
  float disp = 0;              ///< displacement magnitude since loading began (m)
  float dx = 0, dy = 0;        ///< displacement vector since loading began (m)
  float stress = 0;            ///< per-particle mean stress (Pa, compression positive)
};

/// A contact or bond between two particles (indices into particles).
struct SnapshotLink {
  std::int32_t a = 0, b = 0;
  float force = 0;  ///< normal force, positive tension, negative compression (N/m)
  ContactKind kind = ContactKind::Matrix;
  bool bonded = false;
};

struct SnapshotCrack {
  float x = 0, y = 0;    ///< crack centre (the broken bond's contact point)
  float nx = 1, ny = 0;  ///< unit normal of the broken bond (the crack lies perpendicular to it)
  float length = 0;      ///< crack length = bond diameter 2 R_bar
  CrackMode mode = CrackMode::Tension;
  ContactKind kind = ContactKind::Matrix;
  std::int64_t step = 0;
};

struct SnapshotWall {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// Joint plane: points p with nx*px + ny*py = offset.
struct SnapshotPlane {
  float nx = 0, ny = 1, offset = 0;
};

struct Snapshot {
  std::string title;  ///< e.g. "biotite_ucs"
  std::string test;   ///< "UCS", "Brazilian", "biaxial"
  std::int64_t step = 0;
  double time = 0;                               ///< s
  double axial_strain = 0;                       ///< -
  double axial_stress = 0;                       ///< Pa
  float xmin = 0, xmax = 0, ymin = 0, ymax = 0;  ///< specimen bounds for the view
  std::vector<SnapshotParticle> particles;
  std::vector<SnapshotLink> links;
  std::vector<SnapshotCrack> cracks;
  std::vector<SnapshotWall> walls;
  std::vector<SnapshotPlane> planes;
  /// History for the inset plot: one entry per recorded sample up to this step.
  std::vector<float> curve_strain, curve_stress, curve_cracks;
};

}  // namespace bpm2d
