#include "ibvs/experiment/planning/jobs.hpp"

#include <algorithm>

namespace ibvs::experiment {

void JobList::add(std::uint32_t cell, std::uint64_t first, std::uint64_t last) {
  if (last <= first) return;
  ranges_.push_back({cell, first});
  offsets_.push_back(size() + static_cast<std::size_t>(last - first));
}

Job JobList::at(std::size_t i) const {
  const auto it = std::upper_bound(offsets_.begin(), offsets_.end(), i);
  const auto r = static_cast<std::size_t>(it - offsets_.begin());
  const std::size_t start = r == 0 ? 0 : offsets_[r - 1];
  return {ranges_[r].cell, ranges_[r].first + (i - start)};
}

}  // namespace ibvs::experiment
