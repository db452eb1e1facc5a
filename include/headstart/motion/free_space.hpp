// The free space of one footprint: the site shrunk by the radius, minus the obstacles grown
// by it. Exact segment tests against the grown polygons decide every motion.
#pragma once

#include <vector>

#include "headstart/core/geometry.hpp"

namespace headstart {

class Instance;

class FreeSpace {
 public:
  /// Obstacles of `instance` grown by `radiusMeters` (round joins, `pointsPerCircle` a turn).
  FreeSpace(const Instance& instance, double radiusMeters, int pointsPerCircle = 16);

  double radius() const { return radius_; }
  const Box& bounds() const { return bounds_; }
  const std::vector<Polygon>& inflatedObstacles() const { return inflated_; }

  /// Inside the shrunk site and not strictly inside any grown obstacle.
  bool pointFree(Point p) const;
  /// The whole segment stays free (both ends free, no grown obstacle's interior entered).
  bool segmentFree(Point a, Point b) const;
  /// Corners of the grown obstacles where a shortest path may bend: convex, free.
  std::vector<Point> bendCandidates() const;

 private:
  double radius_;
  Box bounds_;
  std::vector<Polygon> inflated_;
  std::vector<Box> boxes_;
};

}  // namespace headstart
