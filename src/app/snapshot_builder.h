// Copies what a frame needs out of the live World into the renderer's plain Snapshot (and what a
// VTK file needs into a VtkFrame). Pure copies on the simulation thread: no GL, and nothing keeps
// a reference to the World, so the render thread never reads live simulation state.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/world.h"
#include "lab/metrics.h"
#include "render/snapshot.h"

namespace bpm2d {

/// The frame at the last sample of `series_so_far` (its step, strain and stress head the title;
/// the whole series feeds the inset). `test_name` is "UCS", "Brazilian" or "biaxial".
///  - fragments: connected components of the intact-bond graph (union-find), numbered by their
///    lowest particle index in increasing order, so the colours are stable from frame to frame;
///  - stress: per-particle mean stress, sigma = -(1 / (pi r^2)) sum (x_c - x_p) (x) f_c over the
///    particle's contacts, bonds and active walls, mean = trace / 2, compression positive;
///  - links: every bonded pair (force = bond tension state.fn minus contact compression
///    contact_fn, bonded = the bond is intact) and every unbonded contact that presses (fn > 0,
///    force = -fn);
///  - walls: each active wall as a segment across the specimen's extent along it.
Snapshot make_snapshot(const World& world, const std::vector<Sample>& series_so_far, const std::string& title,
                       const std::string& test_name);

/// Bonded clusters: fragment id per particle, ids 0, 1, ... in order of each cluster's lowest index.
std::vector<std::int32_t> bonded_fragments(const World& world);

/// Per-particle mean stress (Pa, compression positive), as make_snapshot computes it.
std::vector<double> particle_mean_stress(const World& world);

/// What a ParaView .vtp file of one sample holds (vtk_writer.h writes it on the render thread).
struct VtkFrame {
  std::int64_t step = 0;
  double time = 0.0, axial_strain = 0.0, axial_stress = 0.0;
  struct Particle {
    double x, y, r, vx, vy;
    std::int32_t clump, layer, fragment;
  };
  /// state: 0 unbonded contact, 1 intact bond, 2 broken bond (still a contact pair)
  struct Link {
    std::int32_t a, b;
    double force;  ///< N/m, tension positive (as SnapshotLink)
    std::uint8_t state;
    ContactKind kind;
  };
  struct Crack {
    double x, y, nx, ny, length;
    CrackMode mode;
    ContactKind kind;
    std::int64_t step;
  };
  std::vector<Particle> particles;
  std::vector<Link> links;
  std::vector<Crack> cracks;
};

VtkFrame make_vtk_frame(const World& world, const Sample& sample);

}  // namespace bpm2d
