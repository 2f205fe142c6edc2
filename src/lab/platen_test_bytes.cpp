// A platen test's state as bytes (lab/platen_test.h serialize_platen_test): the one list of its
// fields, read and written by the same code, versioned.
#include <string>
#include <string_view>
#include <vector>

#include "core/bytes.h"
#include "lab/platen_test.h"

namespace bpm2d {

template <class A>
void io(A& a, Sample& s) {
  static_assert(sizeof(Sample) == 8 * sizeof(double), "a field was added: serialise it here");
  io(a, s.step), io(a, s.time), io(a, s.axial_strain), io(a, s.lateral_strain), io(a, s.axial_stress);
  io(a, s.platen_force), io(a, s.cracks_tension), io(a, s.cracks_shear);
}

namespace {
/// The one list of a platen test's state in its bytes (the metrics are computed at its end).
template <class A>
void io_state(A& a, PlatenTestState& st) {
  constexpr std::uint32_t kVersion =
      5;  // 2: kinetic_energy_ratio; 3: loading arcs; 4: biaxial; 5: servo integral
  std::uint32_t version = kVersion;
  io(a, version);
  if (version != kVersion)
    throw CheckpointError("a platen test's bytes of version " + std::to_string(version) + ", not " +
                          std::to_string(kVersion));
  PlatenTestResult& r = st.res;
  io(a, r.kind), io(a, r.series), io(a, r.width), io(a, r.height), io(a, r.tensile_strength), io(a, r.dt);
  io(a, r.dt_over_critical_max), io(a, r.dt_over_critical_max_strain), io(a, r.steps), io(a, r.start_step);
  io(a, r.start_time), io(a, r.stop_reason), io(a, r.kinetic_energy_ratio);
  io(a, st.bottom), io(a, st.top), io(a, st.gauge_left), io(a, st.gauge_right), io(a, st.gauge_width0);
  io(a, st.h0), io(a, st.ramp_time), io(a, st.force_to_stress);
  io(a, st.control.platen_velocity), io(a, st.control.stop), io(a, st.control.stop_reason);
  io(a, st.peak), io(a, st.peak_strain), io(a, st.counted), io(a, st.tension), io(a, st.shear);
  io(a, st.arc_bottom), io(a, st.arc_top), io(a, r.centre);
  io(a, r.confining_stress), io(a, r.lateral_stress);
  io(a, r.confinement_steps), io(a, r.confinement_cracks);
  io(a, st.left), io(a, st.right), io(a, st.lateral_gap0), io(a, st.servo_contacts), io(a, st.peak_cracks);
  io(a, st.servo_integral);
  for (const auto& [k, ratio] : r.kinetic_energy_ratio)
    if (k < 0 || static_cast<std::size_t>(k) >= r.series.size())
      throw CheckpointError("a platen test's bytes name sample " + std::to_string(k) + " of " +
                            std::to_string(r.series.size()));
}
}  // namespace

namespace {
/// `v` as bytes through `io_of` (the writer only reads it).
template <class T, class Io>
std::string write_bytes(const T& v, Io io_of) {
  ByteWriter out;
  io_of(out, const_cast<T&>(v));
  return std::move(out.out);
}

/// A `T` from bytes through `io_of`, all of them read (`what` names them in the error).
template <class T, class Io>
T read_bytes(std::string_view bytes, const char* what, Io io_of) {
  T v;
  ByteReader in{bytes};
  io_of(in, v);
  if (in.pos != bytes.size())
    throw CheckpointError(std::string(what) + " bytes have " + std::to_string(bytes.size() - in.pos) +
                          " bytes left over");
  return v;
}

constexpr auto kSeriesIo = [](auto& a, std::vector<Sample>& series) { io(a, series); };
constexpr auto kStateIo = [](auto& a, PlatenTestState& st) { io_state(a, st); };
}  // namespace

std::string serialize_series(const std::vector<Sample>& series) { return write_bytes(series, kSeriesIo); }

std::vector<Sample> deserialize_series(std::string_view bytes) {
  return read_bytes<std::vector<Sample>>(bytes, "a series'", kSeriesIo);
}

std::string serialize_platen_test(const PlatenTestState& st) { return write_bytes(st, kStateIo); }

PlatenTestState deserialize_platen_test(std::string_view bytes) {
  return read_bytes<PlatenTestState>(bytes, "a platen test's", kStateIo);
}

}  // namespace bpm2d
