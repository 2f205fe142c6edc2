// Laboratory procedures that load a specimen between two rigid platens under velocity control:
// uniaxial compression (UCS), the Brazilian (indirect tension) test and the biaxial test (two
// lateral walls held at a confining stress by a servo).
#pragma once

#include <array>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/world.h"
#include "lab/metrics.h"
#include "lab/settings.h"

namespace bpm2d {

/// Where a Brazilian disk failed (a definition fixed before it judged any run): the cracks logged
/// after the peak sample (the failure that brings the load down), the fraction of them within a
/// band of a sixth of the diameter either side of the loaded diameter (its middle third), and how
/// many of those lie in each third of that diameter. The disk split through its centre when at
/// least half of them lie in the band and each third holds at least one: a crack that runs the
/// loaded diameter, not a disk crushed at one support.
struct BrazilianSplit {
  std::int64_t cracks = 0;     ///< cracks after the peak sample
  double band_fraction = 0.0;  ///< of those, within D / 6 of the loaded diameter
  std::int64_t band_bottom = 0, band_centre = 0, band_top = 0;  ///< band cracks by third (of D)
  bool through_centre = false;
};

/// The BrazilianSplit of `cracks` (the world's log) after world step `after_step`, for a disk of
/// diameter `diameter` centred at `centre`, loaded along the vertical.
BrazilianSplit brazilian_split(const std::vector<CrackEvent>& cracks, std::int64_t after_step, Vec2 centre,
                               double diameter);

struct PlatenTestResult {
  TestKind kind = TestKind::Uniaxial;
  std::vector<Sample> series;
  Metrics metrics;
  double width = 0.0;             ///< m, specimen extent across the loading direction at the start
  double height = 0.0;            ///< m, initial platen gap
  Vec2 centre{0.0, 0.0};          ///< m, the middle of the specimen's extent at the start
  BrazilianSplit split;           ///< Brazilian: where the disk failed (computed at the end)
  double tensile_strength = 0.0;  ///< Pa, Brazilian: 2 F_peak / (pi D t)
  double dt = 0.0;                ///< s, time step used
  /// The largest dt / critical_dt_now() met during loading (every tenth sample and the last):
  /// the step is set once, when loading starts, at dt_safety times the critical step; contacts
  /// that join the neighbour list later can lower the critical step, and this says by how much.
  double dt_over_critical_max = 0.0;
  double dt_over_critical_max_strain = 0.0;  ///< axial strain of the sample where it was met
  /// Quasi-static check: kinetic over strain energy at every tenth sample (kinetic_energy_ratio,
  /// index into series with its value), and its largest value from 10 % of the peak stress up to
  /// the peak (NaN when no checked sample lies there). The kinetic energy is the equations of
  /// motion's, with the mass and body scaling they use. Bound kQuasiStaticRatio (a stated choice).
  std::vector<std::pair<std::int64_t, double>> kinetic_energy_ratio;
  double kinetic_energy_ratio_max = 0.0;
  /// Biaxial: the confining stress asked for (Pa), the lateral walls' stress at each sample (Pa,
  /// by sample; the samples' axial_stress is then the deviatoric sigma_1 - sigma_3), the largest
  /// |sigma_3 - target| / target over the samples up to the peak and after it (0 at zero
  /// confinement), the steps the servo took to install the confinement before the loading and the
  /// cracks it made meanwhile. The lateral strain is the gauges' as in a uniaxial test.
  double confining_stress = 0.0;
  std::vector<double> lateral_stress;
  double confinement_error_max = 0.0, confinement_error_max_post_peak = 0.0;
  std::int64_t confinement_steps = 0;
  std::int64_t confinement_cracks = 0;
  std::int64_t steps = 0;
  std::int64_t start_step = 0;  ///< the world's step count when the test began (Sample::step counts from it)
  double start_time = 0.0;      ///< s, the world's time when the test began (Sample::time counts from it)
  std::string stop_reason;
};

/// The largest kinetic over strain energy a test may show before its peak and still be called
/// quasi-static (summary.json "quasi_static"): one percent, a chosen bound, fixed before it was
/// compared with any run.
constexpr double kQuasiStaticRatio = 0.01;

/// The test could not go on: the assembly blew up (core/blowup.h), the platens passed each other,
/// or a measured stress or strain stopped being a number. `partial` holds the test up to the last
/// good sample (its metrics from those samples), so a run can still write what it had.
class TestFailed : public std::runtime_error {
 public:
  TestFailed(const std::string& what, PlatenTestResult partial_test)
      : std::runtime_error(what), partial(std::move(partial_test)) {}
  PlatenTestResult partial;
};

/// Called after every recorded sample (progress lines, captures). Return false to stop the test.
using SampleObserver = std::function<bool(const World&, const Sample&)>;

/// What an observer may change at a sample boundary (scenario timelines, `bpm2d live`).
struct PlatenControl {
  /// m/s, each platen; starts at the loading velocity. 0 holds the platens, negative unloads
  /// (they move apart). The start-up ramp scales whatever is set here.
  double platen_velocity = 0.0;
  bool stop = false;        ///< end the test after this sample
  std::string stop_reason;  ///< reported as PlatenTestResult::stop_reason when stop is set
};
/// An observer that may steer the loading; it sees the control as the loop will apply it next.
using ControlObserver = std::function<void(const World&, const Sample&, PlatenControl&)>;

/// A platen test in progress: everything the loop carries from one sample to the next, so that a
/// test saved with its World (core/checkpoint.h) after any sample goes on bit for bit.
struct PlatenTestState {
  PlatenTestResult res;                               ///< the samples so far and what the test set up
  std::int32_t bottom = 0, top = 0;                   ///< the platens' indices in World::walls
  std::vector<std::int32_t> gauge_left, gauge_right;  ///< lateral gauge particles
  /// Brazilian loading arcs (TestSettings::loading_arc_deg): the held rim particles, empty when
  /// platens load the specimen. With arcs the two walls are inactive and move with the arcs, so
  /// their gap is still the axial measure.
  std::vector<std::int32_t> arc_bottom, arc_top;
  /// Biaxial: the lateral walls' indices in World::walls (-1: none), their gap at the loading's
  /// start, and each servo wall's particle contacts at the last sample (the servo's gain).
  std::int32_t left = -1, right = -1;
  double lateral_gap0 = 0.0;
  std::array<std::int32_t, 4> servo_contacts{1, 1, 1, 1};    ///< bottom, top, left, right
  std::array<double, 4> servo_integral{0.0, 0.0, 0.0, 0.0};  ///< Pa, each servo wall's integral term
  double gauge_width0 = 0.0;                                 ///< m, the gauges' initial distance
  double h0 = 0.0;                                           ///< m, initial platen gap
  double ramp_time = 0.0;                                    ///< s, of the platens' start-up ramp
  double force_to_stress = 0.0;                              ///< 1/m
  PlatenControl control;
  double peak = 0.0, peak_strain = 0.0;  ///< Pa and strain of the highest sample so far
  std::int64_t peak_cracks = 0;          ///< cracks logged up to that sample
  std::size_t counted = 0;               ///< crack-log entries counted into the samples
  std::int64_t tension = 0, shear = 0;
};

/// The test's start: platens placed on the specimen, time step set, gauges chosen.
PlatenTestState begin_platen_test(World& world, const TestSettings& test);
/// One sample: record_every steps, then the sample, the observer and the stops. Returns false
/// once the test has ended (st.res.stop_reason says why); throws TestFailed as run_platen_test.
bool advance_platen_test(World& world, PlatenTestState& st, const TestSettings& test,
                         const ControlObserver& observer);
/// Throws TestFailed once the test has run `seconds` of wall time, more than test.max_wall_s
/// (run_platen_test calls it after every sample; a resumed run counts from its restart).
void check_platen_test_wall_time(const World& world, PlatenTestState& st, const TestSettings& test,
                                 double seconds);
/// The test's end: steps, the last critical-step check, the metrics.
PlatenTestResult finish_platen_test(const World& world, PlatenTestState& st);

/// A series of samples as bytes and back, exactly (a loop's kept evaluations); throws
/// CheckpointError on bytes that are not one.
std::string serialize_series(const std::vector<Sample>& series);
std::vector<Sample> deserialize_series(std::string_view bytes);

/// A platen test's state as bytes and back (core/bytes.h), for checkpoints; throws
/// CheckpointError on bytes that are not one.
std::string serialize_platen_test(const PlatenTestState& st);
PlatenTestState deserialize_platen_test(std::string_view bytes);

/// Places platens on the specimen's top and bottom, moves them towards each other at the loading
/// velocity (ramped up over ramp_strain), records a sample every record_every steps and stops at the
/// post-peak fraction or the strain limit. The World must come from genesis (walls inactive).
PlatenTestResult run_platen_test(World& world, const TestSettings& test, const SampleObserver& observer = {});
/// The same loop, steered by a ControlObserver. The automatic post-peak stop applies only while
/// the platens close (velocity > 0): a test held or unloaded on purpose is not ended by it.
PlatenTestResult run_platen_test(World& world, const TestSettings& test, const ControlObserver& observer);

}  // namespace bpm2d
