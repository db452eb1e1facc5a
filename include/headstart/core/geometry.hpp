// Planar geometry: points, simple polygons, exact-predicate segment tests, inflation.
#pragma once

#include <vector>

namespace headstart {

/// A point in site coordinates (metres).
struct Point {
  double x = 0.0;
  double y = 0.0;
  friend bool operator==(const Point&, const Point&) = default;
};

/// A simple polygon, vertices counter-clockwise, not closed (last != first).
using Polygon = std::vector<Point>;

struct Box {
  double minX, minY, maxX, maxY;
  bool contains(Point p) const { return p.x >= minX && p.x <= maxX && p.y >= minY && p.y <= maxY; }
};

double distance(Point a, Point b);
double pathLength(const std::vector<Point>& path);
double signedArea(const Polygon& polygon);
Box boundingBox(const Polygon& polygon);

/// True when the polygon is simple (no self-intersection, no repeated vertices) and has area.
bool isSimplePolygon(const Polygon& polygon);

/// True when p lies strictly inside (not on the boundary within `tolerance`).
bool strictlyInside(Point p, const Polygon& polygon, double tolerance = 1e-9);

/// True when the open segment ab passes through the interior of the polygon.
/// Touching the boundary (sliding along an edge, grazing a vertex) is allowed.
bool segmentEntersInterior(Point a, Point b, const Polygon& polygon, const Box& box);

/// Euclidean distance from the segment ab to the polygon (0 when they intersect).
double segmentPolygonDistance(Point a, Point b, const Polygon& polygon);

/// Distance from a point to the polygon (0 inside).
double pointPolygonDistance(Point p, const Polygon& polygon);

/// Minimum distance between two polygons (0 when they overlap).
double polygonDistance(const Polygon& a, const Polygon& b);

/// The polygon grown by `radius` (Minkowski sum with a disk), approximated from outside:
/// every point within `radius` of the input lies inside or on the result. Round joins use
/// `pointsPerCircle` vertices per full turn. The result is one simple polygon, counter-clockwise.
Polygon inflate(const Polygon& polygon, double radius, int pointsPerCircle);

}  // namespace headstart
