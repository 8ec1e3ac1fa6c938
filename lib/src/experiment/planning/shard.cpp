#include "ibvs/experiment/planning/shard.hpp"

#include <algorithm>
#include <charconv>
#include <stdexcept>

#include <fmt/format.h>

#include "ibvs/config/diagnostics.hpp"

namespace ibvs::experiment {

using json = nlohmann::json;

namespace {

bool read_u64(std::string_view s, std::uint64_t& v) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size() && !s.empty();
}
}  // namespace

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  if (slash == std::string::npos || !read_u64(std::string_view(text).substr(0, slash), s.index) ||
      !read_u64(std::string_view(text).substr(slash + 1), s.count))
    throw config::ConfigError("--shard", {{"", fmt::format("expected K/N, e.g. 0/4, got '{}'", text)}});
  if (s.count == 0 || s.index >= s.count)
    throw config::ConfigError("--shard", {{"", fmt::format("expected 0 <= K < N, got {}/{}", s.index, s.count)}});
  return s;
}

std::string to_string(const Shard& s) { return fmt::format("{}/{}", s.index, s.count); }

Plan::Plan(std::vector<std::uint64_t> trials_per_cell, Shard shard)
    : trials_(std::move(trials_per_cell)), offsets_{0}, shard_(shard) {
  for (auto n : trials_) offsets_.push_back(offsets_.back() + n);
}

std::uint64_t Plan::size() const {
  const std::uint64_t t = total(), k = shard_.index, n = shard_.count;
  return t > k ? (t - k + n - 1) / n : 0;
}

Job Plan::job(std::uint64_t local) const {
  const std::uint64_t g = local * shard_.count + shard_.index;
  const auto c = static_cast<std::size_t>(std::upper_bound(offsets_.begin(), offsets_.end(), g) - offsets_.begin()) - 1;
  return {static_cast<std::uint32_t>(c), g - offsets_[c]};
}

std::optional<std::uint64_t> Plan::local_of(std::uint32_t cell, std::uint64_t trial) const {
  if (cell >= trials_.size() || trial >= trials_[cell]) return std::nullopt;
  const std::uint64_t g = offsets_[cell] + trial;
  if (g % shard_.count != shard_.index) return std::nullopt;
  return g / shard_.count;
}

JobList Plan::jobs(std::uint64_t first, std::uint64_t last) const {
  JobList list;
  append_jobs(list, first, last);
  return list;
}

void Plan::append_jobs(JobList& list, std::uint64_t first, std::uint64_t last) const {
  last = std::min(last, size());
  if (shard_.whole()) {  // whole cells at a time
    for (std::uint64_t g = first; g < last;) {
      const Job j = job(g);
      const std::uint64_t end = std::min(last, offsets_[j.cell + 1]);
      list.add(j.cell, j.trial, j.trial + (end - g));
      g = end;
    }
    return;
  }
  for (std::uint64_t i = first; i < last; ++i) {
    const Job j = job(i);
    list.add(j.cell, j.trial, j.trial + 1);
  }
}

json Plan::trial_ranges() const {
  json out = json::array();
  const std::uint64_t n = shard_.count, k = shard_.index;
  for (std::size_t c = 0; c < trials_.size(); ++c) {
    const std::uint64_t off = offsets_[c];
    const std::uint64_t first = (k + n - off % n) % n;  // first trial whose position is k mod n
    const std::uint64_t count = first < trials_[c] ? (trials_[c] - first + n - 1) / n : 0;
    out.push_back({{"cell", c}, {"first", first}, {"step", n}, {"count", count}});
  }
  return out;
}

}  // namespace ibvs::experiment
