#pragma once
// Test support: a TraceSink that keeps every row as the trace writer formats it.
#include <string>
#include <vector>

#include "ibvs/io/csv.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"

namespace ibvs::test {

/// The formatted rows of a trial, split into fields, as trace.csv would hold them.
struct TraceRows final : TraceSink {
  io::CsvRow buf;
  std::vector<std::vector<std::string>> rows;
  void row(const Trial& t) override {
    io::format_trace_row(t, buf);
    rows.push_back(parse_csv(buf.text()).at(0));
  }
};

}  // namespace ibvs::test
