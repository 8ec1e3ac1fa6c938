#include "ibvs/experiment/engines/study.hpp"

#include <optional>
#include <system_error>

#include <fmt/format.h>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/experiment/records/summary.hpp"
#include "ibvs/experiment/records/trials_csv.hpp"
#include "ibvs/experiment/engines/runner.hpp"

namespace ibvs::experiment {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string describe_cell(const std::vector<SweepAxis>& axes, const std::vector<json>& values) {
  std::string s;
  for (std::size_t a = 0; a < axes.size() && a < values.size(); ++a)
    s += fmt::format("{}{}={}", a ? ", " : "", config::clip(axes[a].key),
                     config::clip(values[a].is_string() ? values[a].get<std::string>() : values[a].dump()));
  return s;
}

std::vector<Cell> expand_sweep(const Config& base, std::size_t max_failing) {
  const auto& axes = base.sweep.axes;
  json plain = base.resolved;
  plain.erase("sweep");
  std::size_t n = 1;
  for (const auto& a : axes) n *= a.values.size();
  std::vector<Cell> cells;
  cells.reserve(n);
  std::vector<config::Diagnostic> problems;
  std::size_t failing = 0;
  for (std::size_t c = 0; c < n; ++c) {
    std::vector<json> values(axes.size());
    std::size_t rest = c;
    for (std::size_t a = axes.size(); a-- > 0;) {  // the last axis varies fastest
      values[a] = axes[a].values[rest % axes[a].values.size()];
      rest /= axes[a].values.size();
    }
    json j = plain;
    try {
      for (std::size_t a = 0; a < axes.size(); ++a)
        config::apply_override(j, axes[a].key + "=" + values[a].dump(), base.file);
      cells.push_back({config::parse(j, base.file), std::move(values)});
    } catch (const config::ConfigError& e) {
      if (++failing > max_failing) continue;
      const std::string where = fmt::format("sweep cell {} ({})", c, describe_cell(axes, values));
      for (const auto& d : e.items()) problems.push_back({d.path, where + ": " + d.message});
    }
  }
  if (failing > max_failing)
    problems.push_back({"/sweep", fmt::format("and {} more of the {} sweep cells are not valid configs", failing - max_failing, n)});
  if (!problems.empty()) throw config::ConfigError(base.file, std::move(problems));
  return cells;
}

namespace {

/// The folder of a study: the caller's (o.folder), else o.out taken and claimed here.
struct Folder {
  explicit Folder(const StudyOptions& o) {
    if (o.folder) {
      f = o.folder;
    } else {
      own.emplace(o.out);
      own->claim(o.force);
      f = &*own;
    }
  }
  ResultFolder* f;
  std::optional<ResultFolder> own;
};

/// Runs every trial of every cell into DIR/trials.csv and fills the statistics;
/// the manifest before the first trial and, with the rows' digest, after the last.
StudyResult run_cells(const std::vector<const Config*>& cfgs, StudyOptions o, ResultFolder& folder, Manifest m) {
  StudyResult res;
  res.cells.resize(cfgs.size());
  JobList jobs;
  for (std::size_t c = 0; c < cfgs.size(); ++c) {
    res.requested.push_back(cfgs[c]->monte_carlo.trials);
    res.total += cfgs[c]->monte_carlo.trials;
    jobs.add(static_cast<std::uint32_t>(c), 0, cfgs[c]->monte_carlo.trials);
  }
  folder.set_kind(m.kind);
  o.folder = &folder;
  o.out = folder.dir();
  m.traces = o.traces;
  // Says which config the rows belong to even when the run is killed.
  write_committed(folder, [&] { write_manifest(folder.dir(), m); }, 0);
  o.before_commit = [&](const RunTally& t) {
    Manifest done = m;
    done.rows = RowsRecord{t.done, t.rows_sha256, !t.partial};
    write_manifest(folder.dir(), done);
  };
  res.written.push_back(stream_rows(o.engine ? o.engine : Engine(&run_jobs), cfgs, jobs, o, m.kind == "sweep", res));
  return res;
}

json run_info(const Config& c, const StudyResult& r, const char* kind, const StudyOptions& o) {
  return {{"kind", kind},
          {"ibvs_version", o.ibvs_version},
          {"command_line", o.command_line},
          {"name", c.name},
          {"config", c.file},
          {"config_hash", experiment::config_hash(c.resolved)},
          {"seed", c.seed},
          {"partial", r.partial},
          {"threads", r.threads},
          {"wall_time_s", r.wall_s},
          {"trials_per_second", r.wall_s > 0 ? json(static_cast<double>(r.done) / r.wall_s) : json(nullptr)}};
}

void write_json(const ResultFolder& folder, const char* name, const json& j, StudyResult& r) {
  write_committed(folder, [&] { folder.write_file(name, j.dump(2) + "\n"); }, r.done);
  r.written.push_back(folder / name);
}

}  // namespace

void write_committed(const ResultFolder& folder, const std::function<void()>& write, std::uint64_t rows) {
  try {
    write();
  } catch (const io::WriteError& e) {
    throw io::WriteError(fmt::format("{}; {}", e.what(), folder.finish_hint(rows, folder / "trials.csv")));
  }
}

StudyResult run_monte_carlo(const Config& c, const StudyOptions& o) {
  Folder folder(o);
  StudyResult r = run_cells({&c}, o, *folder.f, o.manifest ? *o.manifest : make_manifest(c, {&c}, false, {}));
  json j = run_info(c, r, "monte_carlo", o);
  j["estimator"] = c.estimator_type;
  j.update(experiment::cell_summary_json(r.cells[0], r.requested[0]));
  write_json(*folder.f, "summary.json", j, r);
  return r;
}

StudyResult run_sweep(const Config& base, const std::vector<Cell>& cells, const StudyOptions& o) {
  Folder folder(o);
  std::vector<const Config*> cfgs;
  for (const auto& c : cells) cfgs.push_back(&c.cfg);
  StudyResult r = run_cells(cfgs, o, *folder.f, o.manifest ? *o.manifest : make_manifest(base, cfgs, true, {}));

  const auto& axes = base.sweep.axes;
  std::string csv = experiment::sweep_header(axes);
  io::CsvRow row;
  json j = run_info(base, r, "sweep", o);
  j["trials_requested"] = r.total;
  j["trials_done"] = r.done;
  j["axes"] = json::array();
  for (const auto& a : axes) j["axes"].push_back({{"key", a.key}, {"values", a.values}});
  j["cells"] = json::array();
  for (std::size_t c = 0; c < cells.size(); ++c) {
    experiment::format_sweep_row(c, cells[c].values, cells[c].cfg.estimator_type, r.cells[c], r.requested[c], row);
    csv += row.end();
    json values = json::object();
    for (std::size_t a = 0; a < axes.size(); ++a) values[axes[a].key] = cells[c].values[a];
    json cj = {{"cell", c}, {"values", values}, {"estimator", cells[c].cfg.estimator_type},
               {"config_hash", experiment::config_hash(cells[c].cfg.resolved)}};
    cj.update(experiment::cell_summary_json(r.cells[c], r.requested[c]));
    j["cells"].push_back(std::move(cj));
  }
  write_committed(*folder.f, [&] { folder.f->write_file("sweep.csv", csv); }, r.done);
  r.written.push_back(*folder.f / "sweep.csv");
  write_json(*folder.f, "summary.json", j, r);
  return r;
}

}  // namespace ibvs::experiment
