#include "app/vtk_writer.h"

#include <cstdio>
#include <functional>

#include "app/output.h"

namespace bpm2d {
namespace {

class Out {
 public:
  std::string text;
  void line(const std::string& s) { text += s + "\n"; }
  void num(double v) { append("%.10g ", v); }
  void num(long long v) { append("%lld ", v); }
  /// One DataArray: `count` tuples of `components`, each component written by `put(i, c)`.
  void array(const char* type, const char* name, int components, std::size_t count,
             const std::function<void(std::size_t, int)>& put) {
    text += std::string("<DataArray type=\"") + type + "\" Name=\"" + name + "\"";
    if (components > 1) text += " NumberOfComponents=\"" + std::to_string(components) + "\"";
    text += " format=\"ascii\">\n";
    for (std::size_t i = 0; i < count; ++i) {
      for (int c = 0; c < components; ++c) put(i, c);
      if (i % 8 == 7 || i + 1 == count) text += "\n";
    }
    text += "</DataArray>\n";
  }

 private:
  template <class T>
  void append(const char* fmt, T v) {
    char buf[48];
    const int n = std::snprintf(buf, sizeof buf, fmt, v);
    text.append(buf, static_cast<std::size_t>(n));
  }
};

}  // namespace

std::string vtp_text(const VtkFrame& f) {
  const std::size_t np = f.particles.size(), nl = f.links.size(), nc = f.cracks.size();
  const std::size_t points = np + 2 * nc, cells = np + nl + nc;
  Out o;
  o.line("<?xml version=\"1.0\"?>");
  o.line("<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">");
  o.line("<PolyData>");
  o.line("<FieldData>");
  const auto field = [&](const char* type, const char* name, double v, bool integer) {
    o.text += std::string("<DataArray type=\"") + type + "\" Name=\"" + name +
              "\" NumberOfTuples=\"1\" format=\"ascii\">";
    if (integer)
      o.num(static_cast<long long>(v));
    else
      o.num(v);
    o.line("</DataArray>");
  };
  field("Float64", "TIME", f.time, false);
  field("Int64", "step", static_cast<double>(f.step), true);
  field("Float64", "axial_strain", f.axial_strain, false);
  field("Float64", "axial_stress_Pa", f.axial_stress, false);
  o.line("</FieldData>");
  o.line("<Piece NumberOfPoints=\"" + std::to_string(points) + "\" NumberOfVerts=\"" + std::to_string(np) +
         "\" NumberOfLines=\"" + std::to_string(nl + nc) + "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">");
  // Crack end points: the crack lies across its bond, perpendicular to the bond normal.
  const auto crack_end = [&](std::size_t k, int end, int c) {
    const VtkFrame::Crack& q = f.cracks[k];
    const double s = (end == 0 ? -0.5 : 0.5) * q.length;
    return c == 0 ? q.x - s * q.ny : q.y + s * q.nx;
  };
  o.line("<Points>");
  o.array("Float64", "Points", 3, points, [&](std::size_t i, int c) {
    if (c == 2) return o.num(0.0);
    if (i < np) return o.num(c == 0 ? f.particles[i].x : f.particles[i].y);
    const std::size_t k = (i - np) / 2;
    o.num(crack_end(k, static_cast<int>((i - np) % 2), c));
  });
  o.line("</Points>");
  o.line("<PointData Scalars=\"radius\" Vectors=\"velocity\">");
  o.array("Float64", "radius", 1, points,
          [&](std::size_t i, int) { o.num(i < np ? f.particles[i].r : 0.0); });
  o.array("Float64", "velocity", 3, points, [&](std::size_t i, int c) {
    o.num(i < np && c < 2 ? (c == 0 ? f.particles[i].vx : f.particles[i].vy) : 0.0);
  });
  o.array("Int32", "clump", 1, points,
          [&](std::size_t i, int) { o.num(static_cast<long long>(i < np ? f.particles[i].clump : -1)); });
  o.array("Int32", "layer", 1, points,
          [&](std::size_t i, int) { o.num(static_cast<long long>(i < np ? f.particles[i].layer : -1)); });
  o.array("Int32", "fragment", 1, points,
          [&](std::size_t i, int) { o.num(static_cast<long long>(i < np ? f.particles[i].fragment : -1)); });
  o.line("</PointData>");
  o.line("<CellData Scalars=\"cell_type\">");
  // Cells: [0, np) particles, [np, np + nl) links, then cracks.
  const auto link = [&](std::size_t i) -> const VtkFrame::Link* {
    return i >= np && i < np + nl ? &f.links[i - np] : nullptr;
  };
  const auto crack = [&](std::size_t i) -> const VtkFrame::Crack* {
    return i >= np + nl ? &f.cracks[i - np - nl] : nullptr;
  };
  o.array("Int32", "cell_type", 1, cells, [&](std::size_t i, int) {
    o.num(static_cast<long long>(i < np ? 0 : i < np + nl ? 1 : 2));
  });
  o.array("Float64", "force_N_per_m", 1, cells,
          [&](std::size_t i, int) { o.num(link(i) ? link(i)->force : 0.0); });
  o.array("Int32", "bond_state", 1, cells,
          [&](std::size_t i, int) { o.num(static_cast<long long>(link(i) ? link(i)->state : -1)); });
  o.array("Int32", "contact_kind", 1, cells, [&](std::size_t i, int) {
    o.num(static_cast<long long>(link(i)    ? static_cast<int>(link(i)->kind)
                                 : crack(i) ? static_cast<int>(crack(i)->kind)
                                            : -1));
  });
  o.array("Int32", "crack_mode", 1, cells, [&](std::size_t i, int) {
    o.num(static_cast<long long>(crack(i) ? static_cast<int>(crack(i)->mode) : -1));
  });
  o.array("Int64", "crack_step", 1, cells,
          [&](std::size_t i, int) { o.num(static_cast<long long>(crack(i) ? crack(i)->step : -1)); });
  o.line("</CellData>");
  o.line("<Verts>");
  o.array("Int64", "connectivity", 1, np, [&](std::size_t i, int) { o.num(static_cast<long long>(i)); });
  o.array("Int64", "offsets", 1, np, [&](std::size_t i, int) { o.num(static_cast<long long>(i + 1)); });
  o.line("</Verts>");
  o.line("<Lines>");
  o.array("Int64", "connectivity", 1, 2 * (nl + nc), [&](std::size_t j, int) {
    const std::size_t i = j / 2;
    if (i < nl) return o.num(static_cast<long long>(j % 2 == 0 ? f.links[i].a : f.links[i].b));
    o.num(static_cast<long long>(np + 2 * (i - nl) + j % 2));
  });
  o.array("Int64", "offsets", 1, nl + nc,
          [&](std::size_t i, int) { o.num(static_cast<long long>(2 * (i + 1))); });
  o.line("</Lines>");
  o.line("</Piece>");
  o.line("</PolyData>");
  o.line("</VTKFile>");
  return std::move(o.text);
}

void write_vtp(const std::filesystem::path& path, const VtkFrame& frame) {
  write_file_atomic(path, vtp_text(frame));
}

}  // namespace bpm2d
