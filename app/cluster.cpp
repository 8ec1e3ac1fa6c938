#include "cluster.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "common.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/experiment/records/summary.hpp"
#include "progress.hpp"

namespace ibvs::app {

namespace fs = std::filesystem;
using experiment::shell_word;
using experiment::Shard;

void add_cluster_options(CLI::App* sub, McOptions& o) {
  sub->add_option("--shard", o.shard,
                  "Run only shard K of N (trials at positions p mod N == K) into its own folder; "
                  "join the shards with ibvs merge")
      ->check(CLI::Validator(
          [](std::string& s) {
            try {
              (void)experiment::parse_shard(s);
              return std::string();
            } catch (const config::ConfigError& e) {
              return e.items().empty() ? std::string(e.what()) : e.items()[0].message;
            }
          },
          "K/N", "shard"));
  sub->add_option("--resume", o.resume,
                  "Finish the interrupted run in DIR: keep its whole rows, run only the missing trials, with the "
                  "config its manifest.json holds (a CONFIG given too must be the same); with --out OTHER, "
                  "write the finished run there and leave DIR as it is")
      ->check(CLI::ExistingDirectory);
}

std::string cluster_help() {
  return std::string("Beyond one machine (docs/monte-carlo.md, \"Beyond one machine\"; folders: docs/results.md):\n") +
         (mpi::available() ? "  mpirun -n R ibvs ... --threads T   R ranks of T threads; rank 0 writes the same files\n"
                           : "  (mpirun: not in this build; cmake -DIBVS_WITH_MPI=ON with libopenmpi-dev)\n") +
         "  --shard K/N --out DIR_K ; ibvs merge DIR_0 ... DIR_N-1 --out DIR   job arrays\n"
         "  --resume DIR [--out OTHER]           finish a run that was interrupted, killed or stopped by a full disk\n";
}

std::optional<experiment::Manifest> resume_manifest(const McOptions& o, bool sweep) {
  if (o.resume.empty()) return std::nullopt;
  const fs::path dir = o.resume;
  if (!fs::exists(dir / experiment::kManifestName))
    throw io::OutputError(fmt::format("--resume {}: there is no manifest.json, so nothing says which config made its "
                                      "rows; refusing to resume",
                                      dir.string()));
  experiment::Manifest m = experiment::read_manifest(dir);
  if (m.kind != (sweep ? "sweep" : "monte_carlo"))
    throw io::OutputError(fmt::format("--resume {}: it holds a {} run; resume it with\n  {} {} --resume {}",
                                      dir.string(), m.kind, shell_word(experiment::command_name()),
                                      m.kind == "sweep" ? "sweep" : "mc", shell_word(dir.string())));
  // A committed trials.csv is trusted only with the digest the run recorded for it.
  experiment::verify_rows(dir, m, !io::entry_type(dir / "trials.csv").empty());
  return m;
}

nlohmann::json starting_config(const McOptions& o, const std::optional<experiment::Manifest>& m, std::string& file) {
  if (!o.config.empty()) {
    file = o.config;
    return config::read_json(o.config);
  }
  if (!m) throw io::OutputError("a CONFIG is required (or --resume DIR, whose manifest.json holds the config)");
  file = m->config_file;
  return m->resolved;
}

Cluster::Cluster(const McOptions& o, const Config& base, std::vector<const Config*> cells, bool sweep,
                 std::optional<experiment::Manifest> m)
    : o_(o), base_(base), cells_(std::move(cells)), sweep_(sweep), hash_(experiment::config_hash(base.resolved)),
      resumed_(std::move(m)) {
  if (!o.shard.empty()) shard_ = experiment::parse_shard(o.shard);
  if (resumed_) {
    out_ = o.out.empty() ? fs::path(o.resume) : fs::path(o.out);
    std::error_code ec;
    in_place_ = fs::weakly_canonical(out_, ec) == fs::weakly_canonical(o.resume, ec);
  } else {
    out_ = study_folder(o, sweep);
  }
  // A resume writes traces exactly when the run it finishes did, so that traces/ ends complete.
  traces_ = resumed_ ? resumed_->traces : o.traces;
  if (resumed_ && o.traces && !resumed_->traces)
    throw io::OutputError(fmt::format("--resume {}: the run wrote no traces, so --traces would give the traces of "
                                      "the trials run now only; resume without --traces, or run the study again "
                                      "with --traces into another folder",
                                      o.resume));
  if (mpi::launched_with_ranks()) {
    mpi_ = &mpi::Session::instance();
    mpi_->begin();
  }
  if (mpi_ && mpi_->rank() != 0) return;  // workers read and write no files
  try {
    check_resume(o);
  } catch (...) {
    if (mpi_) mpi_->end();  // the other ranks wait for work that will not come
    throw;
  }
}

/// Takes the folder, and with --resume checks the config and reads the rows already there.
void Cluster::check_resume(const McOptions& o) {
  if (resumed_) {
    const experiment::Manifest& m = *resumed_;
    if (!o.shard.empty() && (m.shard.index != shard_.index || m.shard.count != shard_.count))
      throw io::OutputError(fmt::format("--resume {}: it holds shard {}, not --shard {}", o.resume,
                                        experiment::to_string(m.shard), o.shard));
    shard_ = m.shard;
    if (m.config_hash != hash_) {
      const auto diff = experiment::first_difference(m.resolved, base_.resolved, "its run", "this command");
      throw io::OutputError(fmt::format(
          "--resume {}: its rows were made with another config ({}); refusing to mix them. Resume it with its own "
          "config:\n  {} {} --resume {}",
          o.resume, diff.value_or("config hash " + m.config_hash + " vs " + hash_),
          shell_word(experiment::command_name()), sweep_ ? "sweep" : "mc", shell_word(o.resume)));
    }
  }
  // The folder written: locked for the whole run, and claimed (resume in place: kept as it is).
  // The rows are read before another folder is made: a refused resume leaves nothing behind.
  std::vector<std::uint64_t> trials;
  for (const Config* c : cells_) trials.push_back(c->monte_carlo.trials);
  plan_ = std::make_unique<experiment::Plan>(trials, shard_);
  if (resumed_ && !in_place_) source_ = std::make_unique<experiment::ResultFolder>(o.resume, true);
  if (resumed_ && in_place_) {
    folder_ = std::make_unique<experiment::ResultFolder>(out_);
    folder_->claim_for_resume(resumed_->kind);
  }
  if (resumed_) {
    const experiment::ResultFolder& from = source_ ? *source_ : *folder_;
    rows_ = std::make_unique<experiment::ExistingRows>(*plan_, from.row_files(), sweep_, false);
  }
  if (!folder_) {
    folder_ = std::make_unique<experiment::ResultFolder>(out_);
    folder_->claim(o.force);
  }
  folder_->set_kind(sweep_ ? "sweep" : "monte_carlo");
  if (resumed_) {
    if (!o.quiet)
      eprint("ibvs: resuming {}{}: {} of {} trials have rows{}{}, running the other {}{}\n", o.resume,
                 in_place_ ? "" : " into " + out_.string(), rows_->present(), plan_->size(),
                 rows_->dropped_partial() && !rows_->unvouched() ? " (a partial last row dropped)" : "",
                 rows_->unvouched() ? fmt::format(" ({} rows past the journal's last entry are run again)", rows_->unvouched())
                                    : "",
                 rows_->missing(),
                 traces_ ? in_place_ ? ", with their traces as the run wrote them"
                                     : fmt::format(", with their traces (those of the trials kept stay in {}/traces)", o.resume)
                         : "");
  }
}

Cluster::~Cluster() {
  if (mpi_) mpi_->end();
}

experiment::Engine Cluster::inner_engine() {
  if (mpi_ && mpi_->size() > 1) return mpi_->coordinator(hash_);
  return experiment::local_engine();
}

std::optional<int> Cluster::serve() {
  if (!mpi_ || mpi_->rank() == 0) return std::nullopt;
  experiment::EngineOptions eo;
  eo.threads = o_.threads;
  eo.hard_stop = &hard_stop();
  eo.overwrite_traces = true;  // rank 0 claimed the folder
  if (traces_) {
    eo.trace_dir = io::Dir::open(out_).sub("traces", true);
    eo.trace_name = [sweep = sweep_](const experiment::Job& j) { return experiment::trace_name(j.cell, j.trial, sweep); };
  }
  install_signal_handlers();
  return mpi_->serve(cells_, eo, hash_);
}

std::optional<int> Cluster::run_shard() {
  if (shard_.whole()) return std::nullopt;
  const experiment::Manifest m = experiment::make_manifest(base_, cells_, sweep_, shard_);
  experiment::ShardRunOptions so;
  so.out = out_;
  so.folder = folder_.get();
  so.traces = traces_;
  so.resuming = resumed_.has_value();
  so.threads = o_.threads;
  so.stop = &stop_requested();
  so.hard_stop = &hard_stop();
  Progress bar(plan_->size(), show_progress(o_.quiet), fmt::format("shard {}", experiment::to_string(shard_)));
  so.progress = [&](std::uint64_t done, std::uint64_t, std::uint64_t ok) { bar.update(done, ok); };
  experiment::Engine inner = inner_engine();
  const experiment::Engine engine = resumed_ ? experiment::resume_engine(*plan_, *rows_, inner) : inner;
  const experiment::ShardRunResult r = experiment::run_shard(cells_, sweep_, *plan_, m, so, engine);
  bar.finish();
  finish();
  if (!o_.quiet)
    oprint("{}: shard {}: {} of {} trials ({} in the whole run), {} converged, {:.3g} s -> {}\n", base_.name,
               experiment::to_string(shard_), r.done, r.total, plan_->total(), r.successes, r.wall_s,
               (out_ / "trials.csv").string());
  return run_exit_code(fmt::format("shard {}", experiment::to_string(shard_)), r, *folder_);
}

void Cluster::prepare(experiment::StudyOptions& so) {
  so.out = out_;
  so.folder = folder_.get();
  so.manifest = experiment::make_manifest(base_, cells_, sweep_, shard_);
  so.traces = traces_;
  so.resuming = resumed_.has_value();
  if (resumed_) so.engine = experiment::resume_engine(*plan_, *rows_, inner_engine());
  else if (mpi_ && mpi_->size() > 1) so.engine = inner_engine();
}

void Cluster::finish() {
  if (resumed_ && in_place_) folder_->remove_stale_rows();
}

}  // namespace ibvs::app
