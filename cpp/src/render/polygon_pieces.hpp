#pragma once
// Convex pieces of triangles for the algorithms that split polygons (painter's, BSP): a
// piece's corners are barycentric weights (3 per corner) of its source triangle, so any
// quantity linear on the triangle (world or screen position, depth) follows from them.
#include <cstddef>
#include <vector>

namespace shapekit::render::detail {

// Splits the polygon `weights` (3 doubles per corner) by a plane given through the signed
// distances of its corners (`distance`, one per corner): corners within eps of the plane go
// to both sides, edges crossing it are cut. O(corners).
inline void split_by_plane(const std::vector<double>& weights, const std::vector<double>& distance, double eps,
                           std::vector<double>& front, std::vector<double>& back) {
  front.clear();
  back.clear();
  const std::size_t n = distance.size();
  auto side = [&](std::size_t i) { return distance[i] > eps ? 1 : (distance[i] < -eps ? -1 : 0); };
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const int si = side(i), sj = side(j);
    const double* wi = &weights[3 * i];
    if (si >= 0) front.insert(front.end(), wi, wi + 3);
    if (si <= 0) back.insert(back.end(), wi, wi + 3);
    if (si * sj < 0) {
      const double t = distance[i] / (distance[i] - distance[j]);
      const double* wj = &weights[3 * j];
      for (int k = 0; k < 3; ++k) {
        const double v = wi[k] + t * (wj[k] - wi[k]);
        front.push_back(v);
        back.push_back(v);
      }
    }
  }
  if (front.size() < 9) front.clear();
  if (back.size() < 9) back.clear();
}

}  // namespace shapekit::render::detail
