#include "ibvs/experiment/engines/resume.hpp"

#include <algorithm>
#include <optional>

#include <fmt/format.h>

#include "ibvs/experiment/engines/study.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/experiment/records/trials_csv.hpp"
#include "ibvs/io/csv.hpp"

namespace ibvs::experiment {

namespace fs = std::filesystem;

TrialsReader::TrialsReader(fs::path path, bool sweep)
    : path_(std::move(path)), in_(path_), sweep_(sweep), cols_(sweep) {
  if (path_.filename() != "trials.csv") {
    journal_ = JournalReader::open(path_);
    if (!journal_)
      throw io::OutputError(fmt::format(
          "{}: no journal ({}) vouches for its rows, so ibvs cannot tell which of them it computed; move the file away "
          "(its trials are then run again)",
          path_.string(), journal_name(path_.filename().string())));
  }
  std::string head;
  std::string want = experiment::trials_header(sweep);
  const bool read = record(head);
  // A study with /occlusion has its counters' columns too: the header says which
  // (the config's hash, checked by the caller, says whether it is this study's).
  if (read && head + "\n" != want && head + "\n" == experiment::trials_header({sweep, true}))
    cols_.occlusion = true, want = experiment::trials_header(cols_);
  if (!read || head + "\n" != want)
    throw io::OutputError(fmt::format("{}: line 1: expected the trials.csv header{} ({}...), found '{}'", path_.string(),
                                      sweep ? " of a sweep" : " of mc", want.substr(0, 20), head.substr(0, 60)));
  digest_.update(want);
}

bool TrialsReader::record(std::string& text) {
  text.clear();
  bool quoted = false, terminated = false;
  while (true) {
    if (!in_.line(part_, terminated, io::kMaxRecordBytes)) {
      partial_ = partial_ || !text.empty();
      return false;
    }
    if (text.size() + part_.size() > io::kMaxRecordBytes)
      throw io::OutputError(fmt::format("{}: line {}: a record longer than {} bytes: not a file ibvs wrote",
                                        path_.string(), next_line_, io::kMaxRecordBytes));
    text += part_;
    for (char c : part_) quoted = c == '"' ? !quoted : quoted;
    ++next_line_;
    if (!terminated) {  // the writer was killed mid-row
      partial_ = true;
      return false;
    }
    if (!quoted) return true;
    text += '\n';  // a quoted field holds a newline
  }
}

bool TrialsReader::next(TrialRow& row) {
  const std::uint64_t at = next_line_;
  if (journal_ && rows_ >= journal_->rows()) {  // past what the journal vouches for: count, do not read
    while (record(text_)) ++unvouched_;
    return false;
  }
  if (!record(text_)) return false;
  line_ = at;
  if (journal_) {
    digest_.update(text_);
    digest_.update("\n");
    if (journal_digest(digest_) != journal_->after(rows_))
      throw io::OutputError(fmt::format(
          "{}: line {}: the row is not what the run wrote (its digest differs from the one {} recorded after it): the "
          "row was edited, or a row before it; refusing to pass it on: '{}'",
          path_.string(), at, journal_->path().filename().string(), text_.substr(0, 80)));
  }
  ++rows_;
  io::split_record(text_, fields_);
  const std::size_t want = experiment::trials_columns(cols_).size();
  if (!experiment::parse_trial_row(fields_, cols_, row))
    throw io::OutputError(fmt::format("{}: line {}: not a trials.csv row ({} fields, expected {})", path_.string(), at,
                                      fields_.size(), want));
  experiment::format_trial_row(row, check_, cols_);
  if (check_.text() != text_)
    throw io::OutputError(fmt::format("{}: line {}: the row does not read back to its own text (edited?): '{}'",
                                      path_.string(), at, text_.substr(0, 80)));
  return true;
}

ExistingRows::ExistingRows(const Plan& plan, std::vector<fs::path> files, bool sweep, bool duplicates_fatal)
    : plan_(plan), files_(std::move(files)), sweep_(sweep), have_(plan.size(), false) {
  std::vector<std::uint64_t> owner;  // file index holding each row, for duplicate messages (merge only)
  if (duplicates_fatal) owner.assign(plan.size(), 0);
  for (std::size_t f = 0; f < files_.size(); ++f) {
    TrialsReader in(files_[f], sweep_);
    TrialRow row;
    std::uint64_t rows = 0;
    std::optional<std::uint64_t> prev;
    while (in.next(row)) {
      const auto local = plan_.local_of(row.cell, row.trial);
      if (!local)
        throw io::OutputError(fmt::format("{}: line {}: trial {}{} is not a job of this run{}", files_[f].string(),
                                          in.line(), row.trial, sweep_ ? fmt::format(" of cell {}", row.cell) : "",
                                          plan_.shard().whole() ? "" : " (shard " + to_string(plan_.shard()) + ")"));
      if (prev && *local <= *prev)
        throw io::OutputError(fmt::format("{}: line {}: trial {} is out of order (rows must be in output order)",
                                          files_[f].string(), in.line(), row.trial));
      prev = local;
      ++rows;
      if (row.outcome == Outcome::interrupted) continue;  // no verdict: run it again
      if (have_[*local]) {
        if (duplicates_fatal)
          throw io::OutputError(fmt::format("trial {}{} is in both {} and {}: duplicated shard?", row.trial,
                                            sweep_ ? fmt::format(" of cell {}", row.cell) : "",
                                            files_[owner[*local]].string(), files_[f].string()));
        continue;
      }
      have_[*local] = true;
      if (duplicates_fatal) owner[*local] = f;
      ++present_;
    }
    per_file_.push_back(rows);
    if (in.dropped_partial()) ++dropped_;
    unvouched_ += in.unvouched();
  }
}

JobList ExistingRows::missing_jobs() const {
  JobList list;
  const std::uint64_t n = plan_.size();
  for (std::uint64_t i = 0; i < n;) {
    if (have_[i]) {
      ++i;
      continue;
    }
    std::uint64_t j = i;
    while (j < n && !have_[j]) ++j;
    plan_.append_jobs(list, i, j);
    i = j;
  }
  return list;
}

void ExistingRows::advance(Cursor& c) {
  while ((c.ok = c.reader->next(c.row))) {
    if (c.row.outcome == Outcome::interrupted) continue;
    c.local = *plan_.local_of(c.row.cell, c.row.trial);  // checked by the scan
    return;
  }
}

void ExistingRows::emit_until(std::uint64_t limit, const RowFn& emit) {
  if (cursors_.empty() && !files_.empty()) {
    for (const auto& f : files_) {
      cursors_.push_back({std::make_unique<TrialsReader>(f, sweep_), {}, 0, false});
      advance(cursors_.back());
    }
  }
  // Few files (resume) or rows dealt round-robin (merge): a scan for the smallest head is enough.
  while (true) {
    std::size_t best = cursors_.size();
    for (std::size_t i = 0; i < cursors_.size(); ++i)
      if (cursors_[i].ok && (best == cursors_.size() || cursors_[i].local < cursors_[best].local)) best = i;
    if (best == cursors_.size() || cursors_[best].local >= limit) return;
    Cursor& c = cursors_[best];
    if (c.local >= emitted_to_) {
      emit(c.local, c.row);
      emitted_to_ = c.local + 1;
    }
    advance(c);
  }
}

Engine resume_engine(const Plan& plan, ExistingRows& rows, Engine inner) {
  return [&plan, &rows, inner = std::move(inner)](std::span<const Config* const> cells, const JobList&,
                                                   const EngineOptions& eo, const RowFn& on_row) {
    const JobList missing = rows.missing_jobs();
    EngineResult r;
    if (missing.size() > 0)
      r = inner(cells, missing, eo, [&](std::size_t, const TrialRow& row) {
        const std::uint64_t p = *plan.local_of(row.cell, row.trial);
        rows.emit_until(p, on_row);
        on_row(p, row);
      });
    rows.emit_until(plan.size(), on_row);  // the rows found after the last new one (all of them if stopped)
    r.dispensed += rows.present();
    return r;
  };
}

Engine replay_engine(const Plan& plan, ExistingRows& rows) {
  return [&plan, &rows](std::span<const Config* const>, const JobList&, const EngineOptions&, const RowFn& on_row) {
    if (rows.missing() > 0)
      throw io::OutputError(fmt::format("{} of {} trials have no row", rows.missing(), plan.size()));
    rows.emit_until(plan.size(), on_row);
    return EngineResult{rows.present(), 1};
  };
}

Engine local_engine() { return Engine(&run_jobs); }

ShardRunResult run_shard(const std::vector<const Config*>& cells, bool sweep, const Plan& plan, const Manifest& m,
                         const ShardRunOptions& o, const Engine& engine) {
  ResultFolder& folder = *o.folder;
  folder.set_kind(m.kind);
  Manifest started = m;
  started.traces = o.traces;
  write_committed(folder, [&] { write_manifest(folder.dir(), started); }, 0);
  ShardRunOptions so = o;
  so.out = folder.dir();
  so.before_commit = [&](const RunTally& t) {
    Manifest done = started;
    done.rows = RowsRecord{t.done, t.rows_sha256, !t.partial};
    write_manifest(folder.dir(), done);
  };
  ShardRunResult res;
  res.cells.resize(cells.size());
  res.total = plan.size();
  stream_rows(engine, cells, plan.jobs(), so, sweep, res);
  return res;
}

}  // namespace ibvs::experiment
