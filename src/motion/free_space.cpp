#include "headstart/motion/free_space.hpp"

#include "headstart/world/instance.hpp"

namespace headstart {

FreeSpace::FreeSpace(const Instance& instance, double radiusMeters, int pointsPerCircle)
    : radius_(radiusMeters),
      bounds_{radiusMeters, radiusMeters, instance.data().siteWidthMeters - radiusMeters,
              instance.data().siteHeightMeters - radiusMeters} {
  for (const Obstacle& ob : instance.obstacles()) {
    inflated_.push_back(inflate(ob.polygon, radiusMeters, pointsPerCircle));
    boxes_.push_back(boundingBox(inflated_.back()));
  }
}

bool FreeSpace::pointFree(Point p) const {
  constexpr double tol = 1e-9;
  if (p.x < bounds_.minX - tol || p.x > bounds_.maxX + tol || p.y < bounds_.minY - tol ||
      p.y > bounds_.maxY + tol)
    return false;
  for (std::size_t o = 0; o < inflated_.size(); ++o)
    if (boxes_[o].contains(p) && strictlyInside(p, inflated_[o])) return false;
  return true;
}

bool FreeSpace::segmentFree(Point a, Point b) const {
  // The shrunk site is convex, so free endpoints keep the segment inside it.
  if (!pointFree(a) || !pointFree(b)) return false;
  for (std::size_t o = 0; o < inflated_.size(); ++o)
    if (segmentEntersInterior(a, b, inflated_[o], boxes_[o])) return false;
  return true;
}

std::vector<Point> FreeSpace::bendCandidates() const {
  std::vector<Point> out;
  for (const Polygon& poly : inflated_) {
    const std::size_t n = poly.size();
    for (std::size_t v = 0; v < n; ++v) {
      const Point& prev = poly[(v + n - 1) % n];
      const Point& cur = poly[v];
      const Point& next = poly[(v + 1) % n];
      const double cross =
          (cur.x - prev.x) * (next.y - cur.y) - (cur.y - prev.y) * (next.x - cur.x);
      if (cross <= 0.0) continue;  // reflex or flat corner: shortest paths never bend there
      if (pointFree(cur)) out.push_back(cur);
    }
  }
  return out;
}

}  // namespace headstart
