// buccal_from_neighbours on a circular arch of radius 25 mm about the origin, insertion axis +z: three
// consecutive teeth 8 mm apart along the arch; the middle one's buccal direction is radial (away from
// the arch centre, where the tongue is), whatever the arch's rotation or the axis' length.
#include <gtest/gtest.h>

#include <cmath>

#include "toothprep/design/arch_direction.hpp"

using namespace toothprep;

TEST(BuccalFromNeighbours, PointsAwayFromTheArchCentre) {
  const double R = 25, step = 8.0 / R;
  for (double phi : {0.0, 0.7, 2.0, -2.5}) {
    auto at = [&](double t) { return Vec3<double>(R * std::cos(t), R * std::sin(t), 3.0); };
    const auto r = buccal_from_neighbours(Vec3<double>(0, 0, 2.5), at(phi), at(phi - step), at(phi + step));
    EXPECT_NEAR((r.outward - Vec3<double>(std::cos(phi), std::sin(phi), 0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(r.offset_mm, R * (1 - std::cos(step)), 1e-9);  // sagitta of the chord
    // The neighbours swapped (distal given first) give the same direction.
    const auto s = buccal_from_neighbours(Vec3<double>(0, 0, 1), at(phi), at(phi + step), at(phi - step));
    EXPECT_NEAR((s.outward - r.outward).norm(), 0.0, 1e-12);
  }
}

TEST(BuccalFromNeighbours, OrthogonalToATiltedAxis) {
  const Vec3<double> axis = Vec3<double>(0.2, -0.1, 1).normalized();
  const auto r = buccal_from_neighbours(axis, Vec3<double>(0, 1, 0), Vec3<double>(-8, 0, 0.5), Vec3<double>(8, 0, -0.5));
  EXPECT_NEAR(r.outward.dot(axis), 0.0, 1e-12);
  EXPECT_NEAR(r.outward.norm(), 1.0, 1e-12);
  EXPECT_GT(r.outward.y(), 0.9);
}

TEST(BuccalFromNeighbours, NeighboursAlongTheAxisAreAnError) {
  EXPECT_THROW(buccal_from_neighbours(Vec3<double>(0, 0, 1), Vec3<double>(1, 0, 0), Vec3<double>(0, 0, -5), Vec3<double>(0, 0, 5)),
               InputError);
}
