#include "agents/estimates.hpp"

#include <fmt/format.h>

#include "agents/zone.hpp"

namespace roboclean {

Estimator::Estimator(const Grid& grid) : grid_(&grid), routes_(grid), searches_(grid) {}

const Estimator::ZoneFacts* Estimator::facts(const Rect& zone) {
  if (last_zone_.second != nullptr && last_zone_.first == zone) return last_zone_.second;
  if (auto it = zones_.find(zone); it != zones_.end()) {
    last_zone_ = {zone, &it->second};
    return &it->second;
  }
  auto entry = first_free_cell(*grid_, zone);
  if (!entry) return nullptr;
  // One breadth-first search from the zone's entry answers every base at once (and which of the
  // zone's cells are reachable); a second one from the sweep's last cell gives the way home.
  ZoneFacts f;
  const std::vector<Cell>& bases = grid_->bases();
  std::vector<Cell> cells = sweep_order(*grid_, zone);
  std::vector<Cell> targets = bases;
  targets.insert(targets.end(), cells.begin(), cells.end());
  std::vector<int32_t> from_entry = searches_.distances_to(*entry, targets);
  f.entry_to_base.assign(from_entry.begin(), from_entry.begin() + std::ptrdiff_t(bases.size()));
  Cell last = cells.front();
  for (size_t i = 0; i < cells.size(); ++i) {
    if (from_entry[bases.size() + i] == kUnreachable) continue;  // a walled-off pocket
    int64_t hop = i == 0 ? 0 : manhattan(last, cells[i]);
    if (hop > 1) hop = routes_.distance(last, cells[i]).value_or(hop);
    f.sweep += kCleanStepsPerCell + (hop > 1 ? hop - 1 : 0);
    last = cells[i];
  }
  f.exit_to_base = searches_.distances_to(last, bases);
  return &zones_.emplace(zone, std::move(f)).first->second;
}

Result<int64_t> Estimator::base_to_zone(size_t base_index, const Rect& zone) {
  if (base_index >= grid_->bases().size()) {
    return fail(Errc::NotFound, fmt::format("no base number {}", base_index + 1));
  }
  const ZoneFacts* f = facts(zone);
  if (f == nullptr) {
    return fail(Errc::Invalid, fmt::format("zone {} has no free cell", to_string(zone)));
  }
  int32_t d = f->entry_to_base[base_index];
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
  // Bids come in bursts (one per auction) while a robot stands still: remember its last answer.
  if (last_to_base_.size() != grid_->bases().size()) {
    last_to_base_.assign(grid_->bases().size(), {Cell{-1, -1}, -1});
  }
  auto& [last_position, last_distance] = last_to_base_[base_index];
  if (last_distance >= 0 && last_position == position) return last_distance;
  Cell base = grid_->bases()[base_index];
  auto d = routes_.distance(position, base);
  if (!d) {
    return fail(Errc::Invalid,
                fmt::format("no route from {} to base {}", to_string(position), base_index + 1));
  }
  last_position = position;
  last_distance = *d;
  return *d;
}

Result<Estimate> Estimator::estimate(Cell position, size_t base_index, const Rect& zone) {
  auto home = to_base(position, base_index);
  if (!home) return std::unexpected(home.error());
  const ZoneFacts* f = facts(zone);
  if (f == nullptr) {
    return fail(Errc::Invalid, fmt::format("zone {} has no free cell", to_string(zone)));
  }
  int32_t out = f->entry_to_base[base_index];
  if (out == kUnreachable) return std::unexpected(base_to_zone(base_index, zone).error());
  int32_t back = f->exit_to_base[base_index];
  return Estimate{*home + out, clean_time(zone), out, f->sweep, back == kUnreachable ? out : back};
}

}  // namespace roboclean
