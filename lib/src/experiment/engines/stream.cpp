#include "ibvs/experiment/engines/stream.hpp"

#include <cassert>
#include <chrono>
#include <optional>

#include <fmt/format.h>

#include "ibvs/experiment/records/journal.hpp"
#include "ibvs/experiment/records/trials_csv.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/io/sha256.hpp"

namespace ibvs::experiment {

namespace fs = std::filesystem;

fs::path stream_rows(const Engine& engine, std::span<const Config* const> cells, const JobList& jobs,
                     const RunOptions& o, bool sweep, RunTally& res) {
  assert(o.folder && "stream_rows needs the run's ResultFolder");
  const ResultFolder& folder = *o.folder;
  std::optional<JournalWriter> journal;  // destroyed after the rows file: it goes when the rows go
  io::AtomicFile trials(folder.handle(), "trials.csv", true);  // the folder was claimed: nothing of an earlier run is there
  const experiment::Columns cols(sweep, experiment::any_occlusion(cells));
  const std::string header = experiment::trials_header(cols);
  trials.keep_on_failure(header.size());
  io::Sha256 digest;
  // Rows reach the file before the journal vouches for them: every 32 KiB of
  // rows (before stdio's own 64 KiB flush, so that a full disk or a kill
  // loses little), and synced to disk about once a second.
  const auto checkpoint = [&](bool sync) {
    if (sync) trials.sync();
    else trials.flush();
    if (journal) journal->flush();
  };
  // A failed write keeps the rows already written (the ones still buffered
  // too, when their file is not what failed) and says how to go on from them.
  const auto kept = [&](const std::exception& e) {
    try {
      checkpoint(true);
    } catch (const io::WriteError&) {
    }
    const std::uint64_t vouched = journal ? journal->vouched() : 0;
    return io::WriteError(fmt::format("{}; {}", e.what(), folder.finish_hint(vouched, trials.temp_path())));
  };
  try {
    journal.emplace(folder.handle(), trials.temp_path().filename().string());
    trials.write(header);
  } catch (const io::WriteError& e) {
    throw kept(e);
  }
  digest.update(header);
  EngineOptions eo;
  eo.threads = o.threads;
  eo.stop = o.stop;
  eo.hard_stop = o.hard_stop;
  eo.overwrite_traces = o.resuming;  // after a claim no trace of an earlier run is there
  if (o.traces) {  // a shard names its traces as an unsharded run does, so that they gather in one folder
    eo.trace_dir = folder.traces();
    eo.trace_name = [sweep](const Job& j) { return trace_name(j.cell, j.trial, sweep); };
  }
  io::CsvRow row;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_sync = t0;
  std::size_t unjournaled = 0;
  EngineResult er;
  try {
    er = engine(cells, jobs, eo, [&](std::size_t, const TrialRow& r) {
      experiment::format_trial_row(r, row, cols);
      const std::string_view text = row.end();
      trials.write(text);
      digest.update(text);
      res.cells[r.cell].add(r);
      ++res.done;
      journal->add(res.done, digest);
      if (r.outcome == Outcome::converged) ++res.successes;
      if (r.outcome == Outcome::error && res.errors++ == 0) res.first_error = r.reason;
      unjournaled += text.size();
      const auto now = std::chrono::steady_clock::now();
      if (now - last_sync > std::chrono::seconds(1)) checkpoint(true), last_sync = now, unjournaled = 0;
      else if (unjournaled > (32u << 10)) checkpoint(false), unjournaled = 0;
      if (o.progress) o.progress(res.done, res.total, res.successes);
    });
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.threads = er.threads;
    checkpoint(true);
    res.rows_sha256 = digest.hex();
    std::uint64_t interrupted = 0;
    for (const auto& s : res.cells) interrupted += s.count(Outcome::interrupted);
    res.partial = res.done < res.total || interrupted > 0;
    if (o.before_commit) o.before_commit(res);
    trials.commit();
  } catch (const io::WriteError& e) {
    throw kept(e);
  } catch (const io::OutputError& e) {  // a trace in the way (a folder under its name)
    throw kept(e);
  }
  return trials.path();
}

}  // namespace ibvs::experiment
