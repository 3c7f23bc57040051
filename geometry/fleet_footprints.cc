#include "flotilla/fleet_footprints.h"

#include <algorithm>
#include <cmath>

namespace flotilla {
namespace {

// a cell's two coordinates in one key, ordered by x then y
uint64_t Key(int64_t ix, int64_t iy) {
  return (static_cast<uint64_t>(ix + (int64_t{1} << 31)) << 32) | static_cast<uint32_t>(iy + (int64_t{1} << 31));
}

}  // namespace

FleetFootprints::FleetFootprints(std::vector<Footprint> footprints) : footprints_(std::move(footprints)) {
  placed_.reserve(footprints_.size());
  for (const Footprint& f : footprints_) {
    placed_.emplace_back(f, 0, 0, 0);
    extent_.push_back(f.Extent());
    largest_extent_ = std::max(largest_extent_, extent_.back());
  }
}

void FleetFootprints::SetObstacles(std::vector<Footprint> obstacles) {
  obstacles_ = std::move(obstacles);
  placed_obstacles_.clear();
  obstacle_extent_.clear();
  for (const Footprint& f : obstacles_) {
    placed_obstacles_.emplace_back(f, 0, 0, 0);
    obstacle_extent_.push_back(f.Extent());
  }
}

NearPair FleetFootprints::ClosestObstacle() {
  NearPair best;
  best.separation = INFINITY;
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    for (size_t i = 0; i < placed_.size(); ++i) {
      const double bound = (placed_[i].centre - placed_obstacles_[k].centre).norm() - extent_[i] - obstacle_extent_[k];
      if (bound >= best.separation) continue;
      const double s = SignedSeparation(placed_[i], placed_obstacles_[k]).distance;
      if (s < best.separation) best = {static_cast<int>(i), static_cast<int>(placed_.size() + k), s};
    }
  }
  return best;
}

void FleetFootprints::Place(size_t i, double x, double y, double psi) { placed_[i] = PlacedFootprint(footprints_[i], x, y, psi); }
void FleetFootprints::Place(size_t i, double x, double y, const Heading& heading) {
  placed_[i] = PlacedFootprint(footprints_[i], x, y, heading);
}

void FleetFootprints::Near(double band, std::vector<NearPair>* out) {
  out->clear();
  const size_t n = placed_.size();
  // each obstacle with every vessel within reach of it (obstacles are few, and may be long)
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    for (size_t i = 0; i < n; ++i) {
      const double reach = extent_[i] + obstacle_extent_[k] + band;
      if ((placed_[i].centre - placed_obstacles_[k].centre).squaredNorm() >= reach * reach) continue;
      const double s = SignedSeparation(placed_[i], placed_obstacles_[k]).distance;
      if (s < band) out->push_back({static_cast<int>(i), static_cast<int>(n + k), s});
    }
  }
  if (n < 2) {
    std::sort(out->begin(), out->end(), [](const NearPair& x, const NearPair& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
    return;
  }
  const double h = 2 * largest_extent_ + band;
  // far off (or not finite): clamped into the outermost cells, where the exact test still decides
  auto cell = [h](double v) {
    const double lim = 2.0e9;
    return std::isnan(v) ? int64_t{0} : static_cast<int64_t>(std::floor(std::clamp(v / h, -lim, lim)));
  };
  // the cells in the last query's order: between steps vessels rarely change cells, so an
  // insertion sort of the nearly sorted keys is linear
  if (cells_.size() != n || h != cell_size_) {
    cells_.resize(n);
    for (size_t i = 0; i < n; ++i) cells_[i].second = static_cast<int>(i);
    cell_size_ = h;
  }
  for (auto& [key, i] : cells_) {
    const Eigen::Vector2d& c = placed_[static_cast<size_t>(i)].centre;
    key = Key(cell(c.x()), cell(c.y()));
  }
  size_t inversions = 0;
  for (size_t p = 1; p < n && inversions <= 8 * n; ++p) {
    for (size_t q = p; q > 0 && cells_[q] < cells_[q - 1]; --q, ++inversions) std::swap(cells_[q], cells_[q - 1]);
  }
  if (inversions > 8 * n) std::sort(cells_.begin(), cells_.end());  // a reshuffled fleet
  auto test = [&](int i, int j) {
    if (i > j) std::swap(i, j);
    const double reach = extent_[static_cast<size_t>(i)] + extent_[static_cast<size_t>(j)] + band;
    if ((placed_[static_cast<size_t>(i)].centre - placed_[static_cast<size_t>(j)].centre).squaredNorm() >= reach * reach) return;
    const double s = SignedSeparation(placed_[static_cast<size_t>(i)], placed_[static_cast<size_t>(j)]).distance;
    if (s < band) out->push_back({i, j, s});
  };
  auto column = [](uint64_t key) { return static_cast<uint32_t>(key >> 32); };
  auto row = [](uint64_t key) { return static_cast<uint32_t>(key & 0xffffffffu); };
  // each cell with itself, the cell above it (next in order), and the three of the next column
  // (x + 1, y - 1 ... y + 1), found by a pointer that only moves forward
  size_t next_column = 0;
  for (size_t begin = 0; begin < n;) {
    const uint64_t key = cells_[begin].first;
    size_t end = begin;
    while (end < n && cells_[end].first == key) ++end;
    for (size_t p = begin; p < end; ++p) {
      for (size_t q = p + 1; q < end; ++q) test(cells_[p].second, cells_[q].second);
    }
    const uint32_t cx = column(key), cy = row(key);
    for (size_t q = end; q < n && column(cells_[q].first) == cx && row(cells_[q].first) == cy + 1; ++q) {
      for (size_t p = begin; p < end; ++p) test(cells_[p].second, cells_[q].second);
    }
    const uint64_t from = (static_cast<uint64_t>(cx + 1) << 32) | (cy == 0 ? 0 : cy - 1);
    if (next_column < end) next_column = end;
    while (next_column < n && cells_[next_column].first < from) ++next_column;
    for (size_t q = next_column; q < n && column(cells_[q].first) == cx + 1 && row(cells_[q].first) <= cy + 1; ++q) {
      for (size_t p = begin; p < end; ++p) test(cells_[p].second, cells_[q].second);
    }
    begin = end;
  }
  std::sort(out->begin(), out->end(), [](const NearPair& x, const NearPair& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
}

NearPair FleetFootprints::Closest() {
  NearPair best;
  best.separation = INFINITY;
  const size_t n = placed_.size();
  if (n < 2) return best;
  order_.resize(n);
  for (size_t i = 0; i < n; ++i) order_[i] = static_cast<int>(i);
  // NaN last (a strict order for the sort); its pairs are never closer than a number
  auto x_of = [&](int i) {
    const double x = placed_[static_cast<size_t>(i)].centre.x();
    return std::isnan(x) ? INFINITY : x;
  };
  std::sort(order_.begin(), order_.end(), [&](int i, int j) {
    const double xi = x_of(i), xj = x_of(j);
    return xi != xj ? xi < xj : i < j;
  });
  for (size_t p = 0; p < n; ++p) {
    const int i = order_[p];
    const PlacedFootprint& a = placed_[static_cast<size_t>(i)];
    for (size_t q = p + 1; q < n; ++q) {
      const int j = order_[q];
      const PlacedFootprint& b = placed_[static_cast<size_t>(j)];
      // sorted by x: no nearer pair further on once the x gap alone is too wide
      if (b.centre.x() - a.centre.x() - extent_[static_cast<size_t>(i)] - largest_extent_ >= best.separation) break;
      const double bound = (b.centre - a.centre).norm() - extent_[static_cast<size_t>(i)] - extent_[static_cast<size_t>(j)];
      if (bound >= best.separation) continue;
      const double s = SignedSeparation(a, b).distance;
      const int lo = std::min(i, j), hi = std::max(i, j);
      if (s < best.separation || (s == best.separation && (lo < best.a || (lo == best.a && hi < best.b)))) best = {lo, hi, s};
    }
  }
  return best;
}

}  // namespace flotilla
