#include <gtest/gtest.h>

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/linestring.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <cmath>

#include "headstart/core/geometry.hpp"
#include "headstart/core/random.hpp"

using namespace headstart;

namespace {
const Polygon kSquare = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
bool enters(Point a, Point b, const Polygon& p) {
  return segmentEntersInterior(a, b, p, boundingBox(p));
}
}  // namespace

TEST(Geometry, SegmentCrossingTheSquareEntersIt) {
  EXPECT_TRUE(enters({-1, 2}, {5, 2}, kSquare));
}
TEST(Geometry, SegmentAlongAnEdgeDoesNotEnter) {
  EXPECT_FALSE(enters({-1, 0}, {5, 0}, kSquare));
}
TEST(Geometry, EdgeItselfDoesNotEnter) {
  EXPECT_FALSE(enters({0, 0}, {4, 0}, kSquare));
}
TEST(Geometry, DiagonalBetweenCornersEnters) {
  EXPECT_TRUE(enters({0, 0}, {4, 4}, kSquare));
}
TEST(Geometry, GrazingACornerDoesNotEnter) {
  EXPECT_FALSE(enters({3, 5}, {5, 3}, {{0, 0}, {4, 0}, {4, 4}}));
}
TEST(Geometry, SegmentFromCornerIntoInteriorEnters) {
  EXPECT_TRUE(enters({0, 0}, {2, 1}, kSquare));
}
TEST(Geometry, SegmentOutsideDoesNotEnter) {
  EXPECT_FALSE(enters({5, 5}, {6, 9}, kSquare));
}
TEST(Geometry, SegmentThroughReflexNotchOfConcavePolygon) {
  // A U shape: the segment across the notch stays outside, one lower down crosses the arms.
  const Polygon u = {{0, 0}, {6, 0}, {6, 6}, {4, 6}, {4, 2}, {2, 2}, {2, 6}, {0, 6}};
  EXPECT_FALSE(enters({2, 6}, {4, 6}, u));
  EXPECT_FALSE(enters({3, 3}, {3, 5.9}, u));
  EXPECT_TRUE(enters({1, 4}, {5, 4}, u));
  EXPECT_FALSE(enters({2, 2}, {4, 2}, u));  // the notch floor is boundary
}

// Differential: our exact test against dense sampling with Boost.Geometry's strict
// point-in-polygon (within) on random segments, many of them touching vertices.
TEST(Geometry, SegmentTestAgreesWithSampledBoostWithin) {
  namespace bg = boost::geometry;
  using BP = bg::model::d2::point_xy<double>;
  bg::model::polygon<BP, false> poly;
  const Polygon hex = {{0, 0}, {3, -1}, {6, 1}, {5, 5}, {2, 4}, {3, 2}};
  for (auto p : hex) poly.outer().emplace_back(p.x, p.y);
  poly.outer().emplace_back(hex[0].x, hex[0].y);
  bg::correct(poly);
  const bg::model::linestring<BP> boundary(poly.outer().begin(), poly.outer().end());
  Rng rng(42);
  int agree = 0, total = 0;
  for (int n = 0; n < 3000; ++n) {
    Point a{rng.uniform(-2, 8), rng.uniform(-3, 7)}, b{rng.uniform(-2, 8), rng.uniform(-3, 7)};
    // Snap some endpoints to vertices to exercise touching cases.
    if (n % 5 == 0) a = hex[rng.below(hex.size())];
    if (n % 7 == 0) b = hex[rng.below(hex.size())];
    if (a == b) continue;
    // Inside, and not on the boundary up to rounding.
    bool sampled = false;
    for (int s = 0; s <= 2000 && !sampled; ++s) {
      const double t = s / 2000.0;
      const BP p(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
      sampled = bg::within(p, poly) && bg::distance(p, boundary) > 1e-9;
    }
    ++total;
    const bool ours = enters(a, b, hex);
    agree += sampled == ours;
    if (sampled != ours)
      ADD_FAILURE() << a.x << ',' << a.y << ' ' << b.x << ',' << b.y << " sampled " << sampled;
  }
  EXPECT_EQ(agree, total);
}

TEST(Geometry, InflatedPolygonContainsEveryPointWithinTheRadius) {
  const Polygon tri = {{0, 0}, {10, 0}, {3, 6}};
  const double r = 1.5;
  const Polygon grown = inflate(tri, r, 16);
  ASSERT_TRUE(isSimplePolygon(grown));
  Rng rng(3);
  int checked = 0;
  for (int n = 0; n < 5000; ++n) {
    const Point p{rng.uniform(-3, 13), rng.uniform(-3, 9)};
    const double d = pointPolygonDistance(p, tri);
    if (d >= r - 1e-9) continue;
    ++checked;
    EXPECT_TRUE(strictlyInside(p, grown, 0.0) || pointPolygonDistance(p, grown) < 1e-9)
        << p.x << "," << p.y << " at distance " << d;
  }
  EXPECT_GT(checked, 1000);
  // And it stays close: no vertex farther than r / cos(pi/16) from the triangle.
  for (const Point& v : grown)
    EXPECT_LE(pointPolygonDistance(v, tri), r / std::cos(M_PI / 16) + 1e-9);
}

TEST(Geometry, SelfIntersectingPolygonIsNotSimple) {
  EXPECT_FALSE(isSimplePolygon({{0, 0}, {4, 4}, {4, 0}, {0, 4}}));
  EXPECT_TRUE(isSimplePolygon(kSquare));
  EXPECT_FALSE(isSimplePolygon({{0, 0}, {1, 1}}));
}

TEST(Geometry, StrictlyInsideExcludesTheBoundary) {
  EXPECT_TRUE(strictlyInside({2, 2}, kSquare));
  EXPECT_FALSE(strictlyInside({0, 2}, kSquare));
  EXPECT_FALSE(strictlyInside({5, 2}, kSquare));
}
