#include "agents/estimates.hpp"

#include <fmt/format.h>

#include "agents/zone.hpp"

namespace roboclean {

Estimator::Estimator(const Grid& grid) : grid_(&grid), routes_(grid) {}

const std::vector<int32_t>* Estimator::base_distances(const Rect& zone) {
  RectKey key{zone.x0, zone.y0, zone.x1, zone.y1};
  auto it = zone_to_bases_.find(key);
  if (it != zone_to_bases_.end()) return &it->second;
  auto entry = first_free_cell(*grid_, zone);
  if (!entry) return nullptr;
  // One breadth-first search from the zone's entry answers every base at once.
  std::vector<int32_t> field = distance_field(*grid_, *entry);
  std::vector<int32_t> per_base;
  per_base.reserve(grid_->bases().size());
  for (Cell base : grid_->bases()) per_base.push_back(field[grid_->index(base)]);
  return &zone_to_bases_.emplace(key, std::move(per_base)).first->second;
}

Result<int64_t> Estimator::base_to_zone(size_t base_index, const Rect& zone) {
  if (base_index >= grid_->bases().size()) {
    return fail(Errc::NotFound, fmt::format("no base number {}", base_index + 1));
  }
  const auto* distances = base_distances(zone);
  if (distances == nullptr) {
    return fail(Errc::Invalid, fmt::format("zone {} has no free cell", to_string(zone)));
  }
  int32_t d = (*distances)[base_index];
  if (d == kUnreachable) {
    return fail(Errc::Invalid,
                fmt::format("zone {} cannot be reached from base {} at {}", to_string(zone),
                            base_index + 1, to_string(grid_->bases()[base_index])));
  }
  return d;
}

Result<int64_t> Estimator::to_base(Cell position, size_t base_index) {
  if (base_index >= grid_->bases().size()) {
    return fail(Errc::NotFound, fmt::format("no base number {}", base_index + 1));
  }
  Cell base = grid_->bases()[base_index];
  auto d = routes_.distance(position, base);
  if (!d) {
    return fail(Errc::Invalid, fmt::format("no route from {} to base {}", to_string(position),
                                           base_index + 1));
  }
  return *d;
}

Result<Estimate> Estimator::estimate(Cell position, size_t base_index, const Rect& zone) {
  auto home = to_base(position, base_index);
  if (!home) return std::unexpected(home.error());
  auto out = base_to_zone(base_index, zone);
  if (!out) return std::unexpected(out.error());
  return Estimate{*home + *out, clean_time(zone), *out};
}

}  // namespace roboclean
