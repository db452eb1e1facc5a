#include "headstart/core/geometry.hpp"

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/geometry/geometries/segment.hpp>
#include <cmath>
#include <numbers>

namespace headstart {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint, /*clockwise=*/false, /*closed=*/true>;
using BMulti = bg::model::multi_polygon<BPolygon>;
using BSegment = bg::model::segment<BPoint>;

namespace {

BPolygon toBoost(const Polygon& polygon) {
  BPolygon result;
  for (const Point& p : polygon) result.outer().emplace_back(p.x, p.y);
  if (!polygon.empty()) result.outer().emplace_back(polygon.front().x, polygon.front().y);
  return result;
}

// Orientation of c relative to the directed line ab: >0 left, <0 right, 0 collinear.
// The tolerance scales with the lengths involved so that near-collinear triples count as
// collinear; this keeps boundary-sliding segments from being reported as crossings.
int orientation(Point a, Point b, Point c) {
  const double cross = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  const double scale =
      (std::abs(b.x - a.x) + std::abs(b.y - a.y)) * (std::abs(c.x - a.x) + std::abs(c.y - a.y));
  const double eps = 1e-12 * scale + 1e-15;
  if (cross > eps) return 1;
  if (cross < -eps) return -1;
  return 0;
}

// Parameter t of the projection of p onto ab, when p lies on the segment ab.
bool onSegment(Point a, Point b, Point p, double& t) {
  if (orientation(a, b, p) != 0) return false;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  if (len2 == 0.0) return false;
  t = ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2;
  return t >= -1e-12 && t <= 1.0 + 1e-12;
}

}  // namespace

double distance(Point a, Point b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

double pathLength(const std::vector<Point>& path) {
  double total = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) total += distance(path[i - 1], path[i]);
  return total;
}

double signedArea(const Polygon& polygon) {
  double twice = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Point& p = polygon[i];
    const Point& q = polygon[(i + 1) % polygon.size()];
    twice += p.x * q.y - q.x * p.y;
  }
  return twice / 2.0;
}

Box boundingBox(const Polygon& polygon) {
  Box box{INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (const Point& p : polygon) {
    box.minX = std::min(box.minX, p.x);
    box.minY = std::min(box.minY, p.y);
    box.maxX = std::max(box.maxX, p.x);
    box.maxY = std::max(box.maxY, p.y);
  }
  return box;
}

bool isSimplePolygon(const Polygon& polygon) {
  if (polygon.size() < 3) return false;
  BPolygon b = toBoost(polygon);
  bg::correct(b);
  return bg::is_valid(b) && bg::area(b) > 0.0;
}

bool strictlyInside(Point p, const Polygon& polygon, double tolerance) {
  const std::size_t n = polygon.size();
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point& a = polygon[j];
    const Point& b = polygon[i];
    // On the boundary: not strictly inside.
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    if (std::hypot(a.x + t * dx - p.x, a.y + t * dy - p.y) <= tolerance) return false;
    if ((a.y > p.y) != (b.y > p.y)) {
      const double xCross = a.x + (p.y - a.y) * dx / dy;
      if (p.x < xCross) inside = !inside;
    }
  }
  return inside;
}

bool segmentEntersInterior(Point a, Point b, const Polygon& polygon, const Box& box) {
  if (std::max(a.x, b.x) < box.minX || std::min(a.x, b.x) > box.maxX ||
      std::max(a.y, b.y) < box.minY || std::min(a.y, b.y) > box.maxY)
    return false;
  const std::size_t n = polygon.size();
  // Parameters along ab where it touches the boundary; the pieces between them are either
  // wholly inside or wholly outside, so one midpoint test per piece decides.
  thread_local std::vector<double> ts;
  ts.assign({0.0, 1.0});
  for (std::size_t i = 0; i < n; ++i) {
    const Point& c = polygon[i];
    const Point& d = polygon[(i + 1) % n];
    const int o1 = orientation(a, b, c), o2 = orientation(a, b, d);
    const int o3 = orientation(c, d, a), o4 = orientation(c, d, b);
    if (o1 * o2 < 0 && o3 * o4 < 0) return true;  // proper crossing
    double t;
    if (onSegment(a, b, c, t)) ts.push_back(t);
  }
  std::sort(ts.begin(), ts.end());
  for (std::size_t i = 1; i < ts.size(); ++i) {
    const double lo = std::clamp(ts[i - 1], 0.0, 1.0), hi = std::clamp(ts[i], 0.0, 1.0);
    if (hi - lo < 1e-12) continue;
    const double mid = 0.5 * (lo + hi);
    const Point m{a.x + mid * (b.x - a.x), a.y + mid * (b.y - a.y)};
    if (strictlyInside(m, polygon, 1e-9)) return true;
  }
  return false;
}

double segmentPolygonDistance(Point a, Point b, const Polygon& polygon) {
  const BSegment s(BPoint(a.x, a.y), BPoint(b.x, b.y));
  BPolygon poly = toBoost(polygon);
  bg::correct(poly);
  return bg::distance(s, poly);
}

double pointPolygonDistance(Point p, const Polygon& polygon) {
  BPolygon poly = toBoost(polygon);
  bg::correct(poly);
  return bg::distance(BPoint(p.x, p.y), poly);
}

double polygonDistance(const Polygon& a, const Polygon& b) {
  BPolygon pa = toBoost(a), pb = toBoost(b);
  bg::correct(pa);
  bg::correct(pb);
  if (bg::intersects(pa, pb)) return 0.0;
  return bg::distance(pa, pb);
}

Polygon inflate(const Polygon& polygon, double radius, int pointsPerCircle) {
  if (radius <= 0.0) return polygon;
  BPolygon input = toBoost(polygon);
  bg::correct(input);
  // Vertices on a circle of radius R = r / cos(pi / n) put every chord of an arc step at
  // distance >= r from the corner, so the polygonal result contains the exact offset.
  const double grown = radius / std::cos(std::numbers::pi / pointsPerCircle);
  BMulti result;
  bg::buffer(input, result, bg::strategy::buffer::distance_symmetric<double>(grown),
             bg::strategy::buffer::side_straight(),
             bg::strategy::buffer::join_round(static_cast<std::size_t>(pointsPerCircle)),
             bg::strategy::buffer::end_flat(), bg::strategy::buffer::point_square());
  Polygon out;
  if (result.empty()) return polygon;
  const auto& ring = result.front().outer();
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) out.push_back({ring[i].x(), ring[i].y()});
  if (signedArea(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace headstart
