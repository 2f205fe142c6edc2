#include "app/output.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "lab/format.h"
#include "lab/input_file.h"
#include "lab/measured_curve.h"

namespace bpm2d {

void check_output_folder(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  const std::string name = "output folder '" + dir.string() + "'";
  std::error_code ec;
  const fs::path abs = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  for (const char* pseudo : {"/proc", "/sys", "/dev"}) {
    const fs::path root(pseudo);
    if (std::mismatch(root.begin(), root.end(), abs.begin(), abs.end()).first == root.end())
      throw InputError(name + " is under " + root.string() + ", which holds no files of results");
  }
  // The folder, or the nearest part of its path that exists: a run creates the rest.
  fs::path at = abs;
  while (!at.empty() && !fs::exists(at, ec) && at.has_parent_path() && at.parent_path() != at)
    at = at.parent_path();
  const fs::file_status st = fs::status(at, ec);
  if (!fs::is_directory(st)) {
    throw InputError(name + (at == abs ? " is a file, not a folder"
                                       : ": '" + at.string() + "' on its path is a file, not a folder"));
  }
  if (::access(at.c_str(), W_OK | X_OK) != 0) {
    throw InputError(name + ": " + (at == abs ? "it" : "'" + at.string() + "'") +
                     " cannot be written into: " + std::strerror(errno));
  }
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp.string() + "'");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp);
      throw std::runtime_error("write failed for '" + tmp.string() + "'");
    }
  }
  std::filesystem::rename(tmp, path);
}

namespace {}  // namespace

std::string series_csv(const PlatenTestResult& r) {
  std::ostringstream o;
  o << "# compression positive; lateral expansion negative; volumetric_2d = axial + lateral;"
       " volumetric_eq5 = axial + 2 lateral (paper eq. 5, cylinder form)\n";
  // A biaxial test adds the lateral walls' stress; its axial_stress is the deviatoric sigma_1 - sigma_3.
  const bool lateral = r.kind == TestKind::Biaxial && r.lateral_stress.size() == r.series.size();
  if (lateral) o << "# biaxial: axial_stress_MPa is the deviatoric stress sigma_1 - sigma_3\n";
  o << "step,time_s,axial_strain,lateral_strain,volumetric_strain_2d,volumetric_strain_eq5,"
       "axial_stress_MPa,platen_force_N_per_m,cracks_tension,cracks_shear,cracks_total"
    << (lateral ? ",lateral_stress_MPa\n" : "\n");
  for (std::size_t i = 0; i < r.series.size(); ++i) {
    const Sample& s = r.series[i];
    o << s.step << ',' << format_number("%.9g", s.time) << ',' << format_number("%.9g", s.axial_strain) << ','
      << format_number("%.9g", s.lateral_strain) << ',' << format_number("%.9g", s.volumetric_2d()) << ','
      << format_number("%.9g", s.volumetric_eq5()) << ',' << format_number("%.9g", s.axial_stress / 1e6)
      << ',' << format_number("%.9g", s.platen_force) << ',' << s.cracks_tension << ',' << s.cracks_shear
      << ',' << s.cracks();
    if (lateral) o << ',' << format_number("%.9g", r.lateral_stress[i] / 1e6);
    o << '\n';
  }
  return o.str();
}

std::vector<Sample> read_series_csv(const std::filesystem::path& path) {
  const Table t = read_table(path);
  const bool lateral = t.header.size() == 12 && t.header[11] == "lateral_stress_MPa";  // biaxial
  if ((t.header.size() != 11 && !lateral) || t.header[0] != "step")
    throw std::runtime_error(path.string() + ":" + std::to_string(t.header_line) +
                             ": expected the series.csv header");
  std::vector<Sample> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const auto& f = t.rows[r];
    double v[11];
    bool ok = f.size() == t.header.size();
    for (std::size_t c = 0; ok && c < 11; ++c) ok = parse_number(f[c], v[c]);
    if (!ok)
      throw std::runtime_error(path.string() + ":" + std::to_string(t.lines[r]) + ": expected " +
                               std::to_string(t.header.size()) +
                               " numbers (step, time_s, ..., cracks_total)");
    Sample s;
    s.step = static_cast<std::int64_t>(v[0]);
    s.time = v[1];
    s.axial_strain = v[2];
    s.lateral_strain = v[3];
    s.axial_stress = v[6] * 1e6;
    s.platen_force = v[7];
    s.cracks_tension = static_cast<std::int64_t>(v[8]);
    s.cracks_shear = static_cast<std::int64_t>(v[9]);
    out.push_back(s);
  }
  return out;
}

std::string cracks_csv(const World& w, const PlatenTestResult& r) {
  std::ostringstream o;
  o << "step,time_s,axial_strain,axial_stress_MPa,x_mm,y_mm,normal_x,normal_y,length_mm,type,"
       "contact_kind,particle_a,particle_b\n";
  auto sample = r.series.begin();
  for (const CrackEvent& c : w.cracks) {
    const std::int64_t step = c.step - r.start_step;
    // A crack's step is the step count when its step began, so the first sample past it counts it
    // (the log is in step order). A crack after the last sample (none in a finished test) takes
    // the last one.
    while (sample != r.series.end() && sample->step <= step) ++sample;
    const Sample* at = sample != r.series.end() ? &*sample : (r.series.empty() ? nullptr : &r.series.back());
    o << step << ',' << format_number("%.9g", c.time - r.start_time) << ','
      << format_number("%.9g", at ? at->axial_strain : 0.0) << ','
      << format_number("%.9g", at ? at->axial_stress / 1e6 : 0.0) << ','
      << format_number("%.6f", c.position.x() * 1e3) << ',' << format_number("%.6f", c.position.y() * 1e3)
      << ',' << format_number("%.6f", c.normal.x()) << ',' << format_number("%.6f", c.normal.y()) << ','
      << format_number("%.6f", c.length * 1e3) << ',' << to_string(c.mode) << ',' << to_string(c.kind) << ','
      << c.a << ',' << c.b << '\n';
  }
  return o.str();
}

}  // namespace bpm2d
