#pragma once
/// \file
/// A deviation map: per-vertex colours on the design mesh from the signed deviation at each vertex, on a
/// diverging colour map clamped to ±range, with a legend (values ↔ colours), and its PLY file.
///
/// Colours: blue (over-reduction, −range) → light grey (0) → red (material left, +range), the
/// end points and midpoint of Moreland's cool–warm map, interpolated linearly in RGB.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "toothprep/io/ply.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/simulation/deviation.hpp"

namespace toothprep::simulation {

/// One legend entry: a deviation value and its colour.
template <class S>
struct LegendStop {
  S value_mm = 0;
  std::array<std::uint8_t, 3> rgb{};
};

template <class S>
struct DeviationMapOptions {
  S range_mm = S(0.3);      ///< colours saturate at ±range
  int legend_stops = 7;     ///< values evenly from −range to +range (odd keeps 0 as a stop)
  DeviationOptions<S> deviation = {};
};

template <class S>
struct DeviationMap {
  std::string convention = kDeviationConvention;
  std::vector<S> vertex_mm;          ///< signed deviation per design vertex (vertex normals)
  VertexColours colours;             ///< #V×3 RGB
  std::vector<LegendStop<S>> legend; ///< increasing values
  std::string legend_text;           ///< e.g. "-0.300 mm: 59 76 192 (over-reduction) ... "
  S range_mm = 0;
  DeviationStats<S> stats;           ///< of the vertex values
};

/// The colour of a signed deviation under ±range clamping.
template <class S>
std::array<std::uint8_t, 3> deviation_colour(S value_mm, S range_mm) {
  constexpr double lo[3] = {59, 76, 192}, mid[3] = {221, 221, 221}, hi[3] = {180, 4, 38};
  double t = range_mm > 0 ? double(value_mm / range_mm) : 0.0;
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, -1.0, 1.0);
  std::array<std::uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k) {
    const double v = t < 0 ? mid[k] + (lo[k] - mid[k]) * (-t) : mid[k] + (hi[k] - mid[k]) * t;
    c[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(std::lround(v));
  }
  return c;
}

/// Colours every vertex of `design` (frame D) by its signed deviation from `prepared` (tree in frame P,
/// design placed by X_PD).
template <class S, TriangleMesh D>
DeviationMap<S> deviation_map(const D& design, const AabbTree<S>& prepared, const Isometry3<S>& X_PD = Isometry3<S>::Identity(),
                              const DeviationMapOptions<S>& opt = {}) {
  DeviationMap<S> map;
  map.range_mm = opt.range_mm;
  const auto smp = sample_surface<S>(design, SamplingOptions<S>{.mode = SampleMode::vertices});
  auto dev = signed_deviation(smp, prepared, X_PD, opt.deviation);
  map.vertex_mm = dev.signed_mm;
  map.stats = dev.stats;
  map.colours.resize(static_cast<Eigen::Index>(map.vertex_mm.size()), 3);
  for (std::size_t v = 0; v < map.vertex_mm.size(); ++v) {
    const auto c = deviation_colour(map.vertex_mm[v], opt.range_mm);
    for (int k = 0; k < 3; ++k) map.colours(static_cast<Eigen::Index>(v), k) = c[static_cast<std::size_t>(k)];
  }
  const int n = std::max(2, opt.legend_stops);
  for (int m = 0; m < n; ++m) {
    const S val = -opt.range_mm + S(2) * opt.range_mm * S(m) / S(n - 1);
    map.legend.push_back({val, deviation_colour(val, opt.range_mm)});
  }
  for (const auto& st : map.legend) {
    char buf[96];
    const char* what = st.value_mm < 0 ? " (over-reduction)" : (st.value_mm > 0 ? " (material left)" : "");
    std::snprintf(buf, sizeof buf, "%+.3f mm: %d %d %d%s\n", double(st.value_mm), st.rgb[0], st.rgb[1], st.rgb[2], what);
    map.legend_text += buf;
  }
  map.legend_text += "values beyond the range take the end colours\n";
  return map;
}

/// Writes the design with the map's vertex colours as a PLY (io/ply.hpp; binary by default) and the
/// legend as `<path>.legend.txt` beside it. Throws IoError when a file cannot be written.
template <class S, TriangleMesh D>
void write_deviation_map_ply(const std::filesystem::path& path, const D& design, const DeviationMap<S>& map,
                             bool binary = true) {
  if (map.colours.rows() != static_cast<Eigen::Index>(num_vertices(design)))
    throw InputError("write_deviation_map_ply: the map does not belong to this mesh (vertex counts differ)");
  PlyWriteOptions po;
  po.binary = binary;
  po.vertex_colours = &map.colours;
  write_ply(path, design, po);
  std::filesystem::path legend = path;
  legend += ".legend.txt";
  std::FILE* f = std::fopen(legend.string().c_str(), "wb");
  if (!f) throw IoError("cannot write '" + legend.string() + "'");
  const std::string text = map.convention + "\n" + map.legend_text;
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  std::fclose(f);
  if (!ok) throw IoError("cannot write '" + legend.string() + "'");
}

}  // namespace toothprep::simulation
