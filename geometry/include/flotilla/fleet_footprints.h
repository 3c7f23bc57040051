// A fleet's footprints placed at their poses: every pair closer than a band (a uniform grid over
// the footprints' centres, then their exact separation), and the closest pair of all (a sweep).
// Both are exact: the grid's cells are as wide as the largest footprint's diameter plus the band,
// so a pair closer than the band is always in neighbouring cells.
#ifndef FLOTILLA_FLEET_FOOTPRINTS_H_
#define FLOTILLA_FLEET_FOOTPRINTS_H_

#include <cstdint>
#include <vector>

#include "flotilla/footprint.h"

namespace flotilla {

struct NearPair {
  int a = -1, b = -1;  // a < b
  double separation = 0;  // SignedSeparation's distance (< 0: overlapping by that much)
};

class FleetFootprints {
 public:
  explicit FleetFootprints(std::vector<Footprint> footprints);
  size_t size() const { return footprints_.size(); }
  const Footprint& footprint(size_t i) const { return footprints_[i]; }

  // vessel i's body pose; every vessel is placed before a query
  void Place(size_t i, double x, double y, double psi);
  void Place(size_t i, double x, double y, const Heading& heading);  // with its cos and sin known
  const PlacedFootprint& placed(size_t i) const { return placed_[i]; }

  // static footprints in the world's frame (obstacles); a vessel's pair with obstacle k has
  // b = size() + k
  void SetObstacles(std::vector<Footprint> obstacles);
  size_t obstacles() const { return obstacles_.size(); }

  // every pair whose separation is below `band` (m, >= 0), obstacles' included, ordered by (a, b)
  void Near(double band, std::vector<NearPair>* out);
  // the pair of least separation (a = b = -1 with fewer than two vessels)
  NearPair Closest();
  // the vessel and obstacle of least separation (a = b = -1 without obstacles)
  NearPair ClosestObstacle();

 private:
  std::vector<Footprint> footprints_;
  std::vector<PlacedFootprint> placed_;
  std::vector<Footprint> obstacles_;
  std::vector<PlacedFootprint> placed_obstacles_;
  std::vector<double> obstacle_extent_;
  std::vector<double> extent_;  // each footprint's farthest point from its centre
  double largest_extent_ = 0;
  // scratch of the queries
  std::vector<std::pair<uint64_t, int>> cells_;  // (cell, vessel), sorted
  double cell_size_ = 0;
  std::vector<int> order_;
};

}  // namespace flotilla

#endif  // FLOTILLA_FLEET_FOOTPRINTS_H_
