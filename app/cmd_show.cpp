// ibvs show DIR: the summary of a result folder (run, mc, sweep, shard, batch)
// as its run printed it, from the files the run left (run.json, summary.json,
// trials.csv, manifest.json); --json prints the record itself.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/json_text.hpp"
#include "ibvs/experiment/engines/resume.hpp"
#include "ibvs/experiment/records/manifest.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/io/csv.hpp"
#include "ibvs/io/dir.hpp"
#include "summary.hpp"

namespace ibvs::app {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct ShowOptions {
  std::string dir;
  bool json = false;
  bool no_color = false;
};

/// What a folder holds, from the files in it.
enum class Kind { none, run, trace_only, monte_carlo, sweep, shard, batch };

json read_json_file(const fs::path& p) {
  { io::InputFile check(p); }  // a regular file, not a link, a FIFO or a device
  try {
    return config::read_json(p.string());  // bounded in size and depth (config/json_text.hpp)
  } catch (const config::ConfigError& e) {
    throw io::OutputError(fmt::format("{} is not the JSON ibvs writes: {}", p.string(), e.what()));
  }
}

/// Whether DIR/trials.csv is what its run recorded (manifest.json's digest and
/// row count): a warning when not, nothing when it is or no manifest says.
std::optional<std::string> rows_warning(const fs::path& dir) {
  if (io::entry_type(dir / experiment::kManifestName).empty()) return std::nullopt;
  try {
    const experiment::Manifest m = experiment::read_manifest(dir);
    experiment::verify_rows(dir, m, true);
  } catch (const io::OutputError& e) {
    return fmt::format("the rows cannot be vouched for, so the summary above is of the rows as they are, not as the "
                       "run wrote them: {}",
                       e.what());
  }
  return std::nullopt;
}

std::string summary_kind(const fs::path& dir) {
  try {
    return read_json_file(dir / "summary.json").value("kind", "");
  } catch (const io::OutputError&) {
    return "";
  }
}

/// The kind of a folder from its own files (never batch: no subfolder is read).
Kind leaf_kind(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_regular_file(dir / "run.json", ec)) return Kind::run;
  if (fs::is_regular_file(dir / "summary.json", ec)) {
    const std::string k = summary_kind(dir);
    if (k == "monte_carlo") return Kind::monte_carlo;
    if (k == "sweep") return Kind::sweep;
  }
  if (fs::is_regular_file(dir / experiment::kManifestName, ec) && fs::is_regular_file(dir / "trials.csv", ec))
    return Kind::shard;
  if (fs::is_regular_file(dir / "trace.csv", ec)) return Kind::trace_only;
  return Kind::none;
}

/// The subfolders that are results of their own (one level down only, so a
/// folder such as $HOME is not walked).
std::vector<fs::path> batch_members(const fs::path& dir) {
  std::vector<fs::path> members;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory(ec) && leaf_kind(e.path()) != Kind::none) members.push_back(e.path());
  std::sort(members.begin(), members.end());
  return members;
}

Kind kind_of(const fs::path& dir) {
  const Kind k = leaf_kind(dir);
  if (k != Kind::none) return k;
  return batch_members(dir).empty() ? Kind::none : Kind::batch;
}

/// The statistics of DIR/trials.csv, cell by cell (as the run tallied them).
void tally_rows(const fs::path& dir, bool sweep, experiment::StudyResult& r) {
  experiment::TrialsReader rows(dir / "trials.csv", sweep);
  experiment::TrialRow row;
  while (rows.next(row)) {
    if (row.cell >= r.cells.size())
      throw io::OutputError(fmt::format("{}/trials.csv line {}: cell {} is not a cell of summary.json ({} cells)",
                                        dir.string(), rows.line(), row.cell, r.cells.size()));
    r.cells[row.cell].add(row);
    ++r.done;
  }
}

/// The run fields of summary.json that the tables show.
void read_run_info(const json& s, experiment::StudyResult& r) {
  r.partial = s.at("partial").get<bool>();
  r.threads = s.at("threads").get<int>();
  r.wall_s = s.at("wall_time_s").get<double>();
}

std::string show_monte_carlo(const fs::path& dir, const json& s) {
  experiment::StudyResult r;
  read_run_info(s, r);
  r.cells.resize(1);
  r.requested = {s.at("trials_requested").get<std::uint64_t>()};
  r.total = r.requested[0];
  tally_rows(dir, false, r);
  r.written = {dir / "trials.csv", dir / "summary.json"};
  return format_mc_summary(s.at("name").get<std::string>(), s.at("estimator").get<std::string>(), r);
}

std::string show_sweep(const fs::path& dir, const json& s) {
  experiment::StudyResult r;
  read_run_info(s, r);
  std::vector<std::string> axes;
  for (const auto& a : s.at("axes")) axes.push_back(a.at("key").get<std::string>());
  std::vector<SweepCellLabel> labels;
  for (const auto& c : s.at("cells")) {
    SweepCellLabel l;
    for (const auto& key : axes) l.values.push_back(c.at("values").at(key));
    l.estimator = c.at("estimator").get<std::string>();
    labels.push_back(std::move(l));
    r.requested.push_back(c.at("trials_requested").get<std::uint64_t>());
    r.total += r.requested.back();
  }
  r.cells.resize(labels.size());
  tally_rows(dir, true, r);
  r.written = {dir / "trials.csv", dir / "sweep.csv", dir / "summary.json"};
  return format_sweep_summary(s.at("name").get<std::string>(), axes, labels, r);
}

std::string show_shard(const fs::path& dir) {
  const experiment::Manifest m = experiment::read_manifest(dir);
  const experiment::Plan plan(m.trials_per_cell, m.shard);
  experiment::StudyResult r;
  r.cells.resize(plan.cells());
  tally_rows(dir, m.kind == "sweep", r);
  std::uint64_t ok = 0;
  for (const auto& c : r.cells) ok += c.successes();
  // The line `ibvs mc --shard` prints, but for its wall time, which no file records.
  return fmt::format("{}: shard {}: {} of {} trials ({} in the whole run), {} converged -> {}\n",
                     m.resolved.value("name", dir.filename().string()), experiment::to_string(m.shard), r.done,
                     plan.size(), plan.total(), ok, (dir / "trials.csv").string());
}

/// An older run folder, with trace.csv but no run.json: what its last row says.
std::string show_trace_only(const fs::path& dir, bool color) {
  io::InputFile in(dir / "trace.csv");
  std::string header, line, last;
  bool terminated = false;
  in.line(header, terminated, io::kMaxRecordBytes);
  std::uint64_t rows = 0;
  while (in.line(line, terminated, io::kMaxRecordBytes))
    if (!line.empty()) last = line, ++rows;
  auto split = [](std::string text) {
    if (!text.empty() && text.back() == '\r') text.pop_back();
    std::vector<std::string> f;
    io::split_record(text, f);
    return f;
  };
  const auto names = split(header), values = split(last);
  std::map<std::string, std::size_t> column;  // a cloud's trace has 5 columns per point: no linear search
  for (std::size_t i = 0; i < names.size(); ++i) column.emplace(names[i], i);
  auto field = [&](const std::string& name) -> std::string {
    const auto it = column.find(name);
    return it == column.end() || it->second >= values.size() ? "-" : values[it->second];
  };
  SummaryText t(color);
  t.headline(dir.string(), "unknown", "(no run.json: a run of an older ibvs; what the last row of trace.csv gives)");
  if (rows == 0) {
    t.field("final error", "no row was written");
  } else {
    t.field("iterations", fmt::format("{} (time {} s)", field("iteration"), field("time")));
    t.field("final error", fmt::format("{} (normalized), {} px", field("error_norm"), field("error_norm_px")));
    std::vector<double> pct;
    std::vector<std::size_t> shown;
    std::size_t n = 0;
    for (; field(fmt::format("z_{}", n)) != "-"; ++n) {
      if (n >= kAllPoints) continue;  // counted, not shown
      const double z = std::stod(field(fmt::format("z_{}", n))), zhat = std::stod(field(fmt::format("zhat_{}", n)));
      pct.push_back(100.0 * std::abs(zhat - z) / z);
      shown.push_back(n);
    }
    std::string per_point = format_points(pct, shown);
    if (n > kAllPoints) per_point += fmt::format("  ({} points in all)", n);
    if (n > 0) t.field("depth error", per_point);
  }
  t.field("trace", fmt::format("{} ({} rows)", t.paint((dir / "trace.csv").string(), Tone::path), rows));
  return t.str();
}

std::string show_one(const fs::path& dir, Kind k, bool color) {
  switch (k) {
    case Kind::run: return format_run_summary(run_summary_from_record(read_json_file(dir / "run.json"), dir), color);
    case Kind::trace_only: return show_trace_only(dir, color);
    case Kind::monte_carlo: return show_monte_carlo(dir, read_json_file(dir / "summary.json"));
    case Kind::sweep: return show_sweep(dir, read_json_file(dir / "summary.json"));
    case Kind::shard: return show_shard(dir);
    default: return "";
  }
}

json record_of(const fs::path& dir, Kind k) {
  switch (k) {
    case Kind::run: return read_json_file(dir / "run.json");
    case Kind::monte_carlo:
    case Kind::sweep: return read_json_file(dir / "summary.json");
    case Kind::shard: return read_json_file(dir / experiment::kManifestName);
    case Kind::trace_only: return {{"kind", "trace_only"}, {"trace", (dir / "trace.csv").string()}};
    default: return nullptr;
  }
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::run: return "run";
    case Kind::trace_only: return "run (trace only)";
    case Kind::monte_carlo: return "mc";
    case Kind::sweep: return "sweep";
    case Kind::shard: return "shard";
    case Kind::batch: return "batch";
    case Kind::none: break;
  }
  return "-";
}

/// The status word of a member for the batch's list.
std::string member_status(const fs::path& dir, Kind k) {
  try {
    const json j = record_of(dir, k);
    if (k == Kind::run) return j.value("status", "?");
    if (k == Kind::monte_carlo || k == Kind::sweep) return j.value("partial", false) ? "partial" : "done";
    if (k == Kind::shard) return j.contains("rows") && j["rows"].value("complete", false) ? "done" : "partial";
  } catch (const std::exception&) {
    return "unreadable";
  }
  return "unknown";
}

/// A number of a record ("-" when absent or null: not finite) in the format f.
std::string num(const json& j, const char* f) {
  return j.is_number() ? fmt::format(fmt::runtime(f), j.get<double>()) : "-";
}

/// A field of a record, "-" when it is absent.
const json& at(const json& j, std::initializer_list<const char*> path) {
  static const json none;
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return none;
    p = &(*p)[k];
  }
  return *p;
}

/// Rows of text as columns two spaces apart, each as wide as its widest cell, under an indent.
std::string columns(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> w;
  for (const auto& r : rows) {
    w.resize(std::max(w.size(), r.size()));
    for (std::size_t c = 0; c < r.size(); ++c) w[c] = std::max(w[c], r[c].size());
  }
  std::string out;
  for (const auto& r : rows) {
    std::string line = " ";
    for (std::size_t c = 0; c < r.size(); ++c)
      line += c + 1 < r.size() ? fmt::format(" {:<{}} ", r[c], w[c]) : " " + r[c];
    out += line + "\n";
  }
  return out;
}

/// The members of a batch side by side: one table of its runs and one of its mc, each when
/// there are two or more (a sweep prints its own table of cells).
std::string comparison_tables(const std::vector<fs::path>& members) {
  std::vector<std::vector<std::string>> runs = {
      {"run", "estimator", "status", "iterations", "error px", "depth % mean", "depth % max"}};
  std::vector<std::vector<std::string>> mcs = {
      {"mc", "estimator", "trials", "success %", "95 % interval", "iter med", "depth % med", "depth % p90"}};
  for (const auto& m : members) {
    const Kind k = leaf_kind(m);
    try {
      const json j = record_of(m, k);
      const std::string name = m.filename().string();
      if (k == Kind::run)
        runs.push_back({name, j.value("estimator", "?"), j.value("status", "?"), num(at(j, {"iterations"}), "{:.0f}"),
                        num(at(j, {"final_error_norm_px"}), "{:.4g}"), num(at(j, {"depth_error_pct_mean"}), "{:.3g}"),
                        num(at(j, {"depth_error_pct_max"}), "{:.3g}")});
      else if (k == Kind::monte_carlo) {
        const json& ci = at(j, {"success_rate_ci95"});
        const bool has_ci = ci.is_array() && ci.size() == 2 && ci[0].is_number() && ci[1].is_number();
        mcs.push_back({name, j.value("estimator", "?"), num(at(j, {"trials_done"}), "{:.0f}"),
                       num(j.value("success_rate", json()).is_number() ? json(100 * j["success_rate"].get<double>()) : json(), "{:.1f}"),
                       has_ci ? fmt::format("{:.1f} .. {:.1f}", 100 * ci[0].get<double>(), 100 * ci[1].get<double>()) : "-",
                       num(at(j, {"iterations_to_converge", "median"}), "{:.4g}"),
                       num(at(j, {"final_depth_error_pct", "median"}), "{:.3g}"),
                       num(at(j, {"final_depth_error_pct", "p90"}), "{:.3g}")});
      }
    } catch (const std::exception&) {
      // An unreadable record is said in the member list and in its own summary.
    }
  }
  std::string out;
  if (runs.size() > 2) out += "\n" + columns(runs);
  if (mcs.size() > 2) out += "\n" + columns(mcs);
  return out;
}

int run_show(const ShowOptions& o) {
  const fs::path dir = o.dir;
  std::error_code ec;
  const Kind k = fs::is_directory(dir, ec) ? kind_of(dir) : Kind::none;
  if (k == Kind::none)
    throw io::OutputError(fmt::format(
        "{} is not a result folder: expected run.json or trace.csv (ibvs run), summary.json with trials.csv (ibvs "
        "mc, ibvs sweep), manifest.json with trials.csv (a --shard run), or folders of those (ibvs batch)",
        dir.string()));
  const bool color = color_enabled(stdout, o.no_color);
  try {
    if (k != Kind::batch) {
      oprint("{}", o.json ? record_of(dir, k).dump(2) + "\n" : show_one(dir, k, color));
      if (const auto w = rows_warning(dir)) {
        std::fflush(stdout);
        eprint("ibvs show: {}\n", *w);
        return kBadInput;
      }
      return kOk;
    }
    const auto members = batch_members(dir);
    if (o.json) {
      json all = json::object();
      for (const auto& m : members) all[m.filename().string()] = record_of(m, leaf_kind(m));
      oprint("{}\n", all.dump(2));
      return kOk;
    }
    std::size_t w = 6;
    for (const auto& m : members) w = std::max(w, m.filename().string().size());
    oprint("{}: batch of {} results\n", dir.string(), members.size());
    for (const auto& m : members)
      oprint("  {:<{}}  {:<16}  {}\n", m.filename().string(), w, kind_name(leaf_kind(m)), member_status(m, leaf_kind(m)));
    oprint("{}", comparison_tables(members));
    int code = kOk;
    for (const auto& m : members) {
      oprint("\n== {}\n{}", m.string(), show_one(m, leaf_kind(m), color));
      if (const auto warning = rows_warning(m)) {
        std::fflush(stdout);
        eprint("ibvs show: {}: {}\n", m.string(), *warning);
        code = kBadInput;
      }
    }
    return code;
  } catch (const json::exception& e) {
    throw io::OutputError(fmt::format("{}: a record lacks what ibvs writes ({})", dir.string(), e.what()));
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const io::OutputError*>(&e)) throw;
    throw io::OutputError(fmt::format("{}: {}", dir.string(), e.what()));
  }
}

}  // namespace

void setup_show(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ShowOptions>();
  CLI::App* sub = app.add_subcommand("show", "Print the summary of a result folder (run, mc, sweep, shard, batch) again");
  sub->add_option("dir", o->dir, "A folder ibvs wrote: run, mc, sweep, --shard or batch")->required();
  sub->add_flag("--json", o->json, "Print the record (run.json, summary.json, the manifest) instead of the summary");
  sub->add_flag("--no-color", o->no_color, "No colour (also: NO_COLOR=1)");
  sub->footer(
      "Examples:\n"
      "  ibvs show results/visp-tutorial/run          # the summary `ibvs run` printed\n"
      "  ibvs show results/four-points-mc/mc --json   # summary.json\n"
      "  ibvs show results/four-points-mc             # every result of that config (run, mc, sweep, ...)\n"
      "A run folder is read from run.json (an older one with only trace.csv: its last row); mc and sweep\n"
      "from summary.json and trials.csv; a shard from manifest.json and trials.csv; a batch folder lists\n"
      "its members, compares them (a table of its runs and one of its mc, when there are two or more),\n"
      "then prints each one's summary. docs/file-formats.md.\n"
      "Exit status: 0 shown; 2 not a result folder, a record that cannot be read, or rows that do not match\n"
      "the digest their manifest.json records (the summary is printed, then what does not match).");
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_show(*o); }); });
}

}  // namespace ibvs::app
