#pragma once
// The unit of work of a study: trial k of cell c, and the ordered list of them
// that a plan hands to an engine (engines/engine.hpp).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ibvs::experiment {

struct Job {
  std::uint32_t cell = 0;
  std::uint64_t trial = 0;
};

/// An ordered list of jobs kept as ranges [first, last) of trials of a cell,
/// so that 10^8 trials take no memory. Position i of the list is row i of the output.
class JobList {
 public:
  void add(std::uint32_t cell, std::uint64_t first, std::uint64_t last);
  std::size_t size() const { return offsets_.empty() ? 0 : offsets_.back(); }
  Job at(std::size_t i) const;

 private:
  struct Range {
    std::uint32_t cell;
    std::uint64_t first;
  };
  std::vector<Range> ranges_;
  std::vector<std::size_t> offsets_;  // end position of each range
};

}  // namespace ibvs::experiment
