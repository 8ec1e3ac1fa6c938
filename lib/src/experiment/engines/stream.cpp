#include "ibvs/experiment/engines/stream.hpp"

#include <cassert>
#include <chrono>

#include <fmt/format.h>

#include "ibvs/io/atomic_file.hpp"
#include "ibvs/io/sha256.hpp"
#include "ibvs/experiment/records/trials_csv.hpp"

namespace ibvs::experiment {

namespace fs = std::filesystem;

fs::path stream_rows(const Engine& engine, std::span<const Config* const> cells, const JobList& jobs,
                     const RunOptions& o, bool sweep, RunTally& res) {
  assert(o.folder && "stream_rows needs the run's ResultFolder");
  const ResultFolder& folder = *o.folder;
  io::AtomicFile trials(folder / "trials.csv", true);  // the folder was claimed: nothing of an earlier run is there
  const std::string header = io::trials_header(sweep);
  trials.keep_on_failure(header.size());
  io::Sha256 digest;
  // A failed write keeps the rows already on disk and says how to go on from them.
  const auto kept = [&](const io::WriteError& e) {
    return io::WriteError(fmt::format("{}; {}", e.what(), folder.finish_hint(count_rows(trials.temp_path()), trials.temp_path())));
  };
  try {
    trials.write(header);
  } catch (const io::WriteError& e) {
    throw kept(e);
  }
  digest.update(header);
  EngineOptions eo;
  eo.threads = o.threads;
  eo.stop = o.stop;
  eo.hard_stop = o.hard_stop;
  eo.overwrite_traces = true;  // the claim removed the traces of an earlier run; these are ours
  if (o.traces) {  // a shard names its traces as an unsharded run does, so that they gather in one folder
    const fs::path dir = folder / "traces";
    io::ensure_directory(dir);
    eo.trace_path = [dir, sweep](const Job& j) {
      return dir / (sweep ? fmt::format("cell_{:03}_trial_{:05}.csv", j.cell, j.trial)
                          : fmt::format("trial_{:05}.csv", j.trial));
    };
  }
  io::CsvRow row;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_flush = t0;
  EngineResult er;
  try {
    er = engine(cells, jobs, eo, [&](std::size_t, const TrialRow& r) {
      io::format_trial_row(r, row, sweep);
      const std::string_view text = row.end();
      trials.write(text);
      digest.update(text);
      res.cells[r.cell].add(r);
      ++res.done;
      if (r.outcome == Outcome::converged) ++res.successes;
      if (r.outcome == Outcome::error && res.errors++ == 0) res.first_error = r.reason;
      const auto now = std::chrono::steady_clock::now();
      if (now - last_flush > std::chrono::seconds(1)) trials.flush(), last_flush = now;
      if (o.progress) o.progress(res.done, res.total, res.successes);
    });
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.threads = er.threads;
    trials.commit();
  } catch (const io::WriteError& e) {
    throw kept(e);
  }
  res.rows_sha256 = digest.hex();
  std::uint64_t interrupted = 0;
  for (const auto& s : res.cells) interrupted += s.count(Outcome::interrupted);
  res.partial = res.done < res.total || interrupted > 0;
  return trials.path();
}

}  // namespace ibvs::experiment
