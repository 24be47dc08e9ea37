#pragma once
/// \file
/// Structured-grid assembly for the phantom generator: rings of vertices stacked along a profile and
/// stitched into triangles with a consistent orientation.
///
/// Convention: rings are ordered counter-clockwise seen from +z and stacked in the order of the
/// profile (bottom to top). Stitching ring L to the next ring U gives triangles whose right-hand normal
/// points to the outside of a surface that runs counter-clockwise around +z and upwards, i.e. the
/// outward normal of a tooth-like surface. A ring of size 1 is a pole (a fan is made).

#include <array>
#include <cstdint>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::phantom::detail {

class GridBuilder {
 public:
  /// Appends a ring of points; returns its vertex ids.
  std::vector<int> add_ring(const std::vector<Vec3<double>>& pts) {
    std::vector<int> ids;
    ids.reserve(pts.size());
    for (const auto& p : pts) {
      ids.push_back(static_cast<int>(v_.size()));
      v_.push_back(p);
    }
    return ids;
  }

  /// Stitches ring L to ring U (sizes may differ; ring starts are aligned). Returns #faces added.
  /// `flip` reverses the orientation of the added faces.
  int strip(const std::vector<int>& L, const std::vector<int>& U, std::uint8_t label, bool flip = false) {
    const std::size_t nl = L.size(), nu = U.size();
    const std::size_t before = f_.size();
    if (nu == 1 && nl > 1) {
      for (std::size_t i = 0; i < nl; ++i) add(L[i], L[(i + 1) % nl], U[0], label, flip);
    } else if (nl == 1 && nu > 1) {
      for (std::size_t j = 0; j < nu; ++j) add(L[0], U[(j + 1) % nu], U[j], label, flip);
    } else {
      std::size_t i = 0, j = 0;
      while (i < nl || j < nu) {
        const bool lower = i < nl && (j == nu || (i + 1) * nu <= (j + 1) * nl);
        if (lower) {
          add(L[i], L[(i + 1) % nl], U[j % nu], label, flip);
          ++i;
        } else {
          add(L[i % nl], U[(j + 1) % nu], U[j], label, flip);
          ++j;
        }
      }
    }
    return static_cast<int>(f_.size() - before);
  }

  /// Open strip between two open polylines of equal size (no wrap-around), for sheets.
  void open_strip(const std::vector<int>& L, const std::vector<int>& U, std::uint8_t label, bool flip = false) {
    for (std::size_t i = 0; i + 1 < L.size(); ++i) {
      add(L[i], L[i + 1], U[i + 1], label, flip);
      add(L[i], U[i + 1], U[i], label, flip);
    }
  }

  /// Closes a thin convex ring (counter-clockwise seen from +z, elongated along x) with a zigzag of
  /// #ring − 2 triangles between its two long sides, starting at vertex `hi` (the +x end) and advancing
  /// the side whose next vertex lies further towards +x. No interior vertices, no slivers across the ring.
  void zipper(const std::vector<int>& ring, std::size_t hi, std::uint8_t label) {
    const std::size_t n = ring.size();
    auto x = [&](std::size_t k) { return v_[static_cast<std::size_t>(ring[k % n])].x(); };
    std::size_t a = (hi + 1) % n, b = (hi + n - 1) % n;
    add(ring[b], ring[hi], ring[a], label, false);
    while ((a + 1) % n != b) {
      const std::size_t an = (a + 1) % n, bn = (b + n - 1) % n;
      if (x(an) >= x(bn)) {
        add(ring[b], ring[a], ring[an], label, false);
        a = an;
      } else {
        add(ring[b], ring[a], ring[bn], label, false);
        b = bn;
      }
    }
  }

  const std::vector<Vec3<double>>& vertices() const { return v_; }
  const std::vector<std::uint8_t>& labels() const { return lab_; }
  std::size_t num_faces() const { return f_.size(); }

  TriMesh<double> mesh() const {
    TriMesh<double> m;
    m.V.resize(static_cast<Eigen::Index>(v_.size()), 3);
    for (std::size_t i = 0; i < v_.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = v_[i].transpose();
    m.F.resize(static_cast<Eigen::Index>(f_.size()), 3);
    for (std::size_t i = 0; i < f_.size(); ++i)
      m.F.row(static_cast<Eigen::Index>(i)) << f_[i][0], f_[i][1], f_[i][2];
    return m;
  }

 private:
  void add(int a, int b, int c, std::uint8_t label, bool flip) {
    if (flip) f_.push_back({a, c, b});
    else f_.push_back({a, b, c});
    lab_.push_back(label);
  }
  std::vector<Vec3<double>> v_;
  std::vector<std::array<int, 3>> f_;
  std::vector<std::uint8_t> lab_;
};

}  // namespace toothprep::phantom::detail
