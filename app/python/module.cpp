// _ibvs, the C++ half of `import ibvs` (docs/python.md): configs loaded and
// checked by the library, one trial run into memory (its trace as the numbers
// trace.csv holds, and what run.json says of it), and the rows of an mc or a
// sweep as the columns of trials.csv. The pure-Python half (ibvs/__init__.py)
// adds the argument conveniences and pandas.
//
// Every run goes through the same library calls as the CLI (trial_setup,
// run_trial, expand_sweep, run_jobs), so the numbers are the CLI's for the
// same config and seed. The C++ work runs with the GIL released.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <charconv>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/json_text.hpp"
#include "ibvs/experiment/engines/runner.hpp"
#include "ibvs/experiment/engines/study.hpp"
#include "ibvs/experiment/planning/draw.hpp"
#include "ibvs/experiment/records/stats.hpp"
#include "ibvs/experiment/records/summary.hpp"
#include "ibvs/experiment/records/trial_row.hpp"
#include "ibvs/experiment/records/trials_csv.hpp"
#include "ibvs/io/csv.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/footprint.hpp"
#include "ibvs/sim/trial.hpp"
#include "version.hpp"

namespace py = pybind11;

namespace ibvs::python {

namespace {

using json = nlohmann::json;
using ConfigPtr = std::shared_ptr<Config>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- JSON to Python ------------------------------------------------------

py::object to_python(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return py::none();
    case json::value_t::boolean: return py::bool_(j.get<bool>());
    case json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case json::value_t::number_float: return py::float_(j.get<double>());
    case json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case json::value_t::array: {
      py::list l;
      for (const auto& x : j) l.append(to_python(x));
      return l;
    }
    case json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    default: return py::none();  // binary and discarded values never come out of a config
  }
}

template <class T>
py::array_t<T> array_of(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

// ---- Configs ---------------------------------------------------------------

ConfigPtr shared(Config c) { return std::make_shared<Config>(std::move(c)); }

/// --vary KEY=V1,V2,... as `ibvs sweep` merges it: the axis of that key in
/// /sweep/vary replaced, or a new axis appended.
void merge_vary(json& j, const std::string& key, json values) {
  if (!j.contains("sweep") || !j["sweep"].is_object()) j["sweep"] = json::object();
  json& vary = j["sweep"]["vary"];
  if (!vary.is_array()) vary = json::array();
  auto it = std::find_if(vary.begin(), vary.end(),
                         [&](const json& a) { return a.is_object() && a.value("key", "") == key; });
  if (it != vary.end()) (*it)["values"] = std::move(values);
  else vary.push_back({{"key", key}, {"values", std::move(values)}});
}

/// JSON text (a config, from a Python dict) with --set overrides, checked.
ConfigPtr parse_text(const std::string& text, const std::string& file, const std::vector<std::string>& sets) {
  json j = config::parse_json_text(text, file);
  for (const auto& s : sets) config::apply_override(j, s, file);
  return shared(config::parse(j, file));
}

/// The config's resolved JSON with more overrides and sweep axes (each values
/// list given as JSON text), checked again under the same file name.
ConfigPtr with_changes(const Config& c, const std::vector<std::string>& sets,
                       const std::vector<std::pair<std::string, std::string>>& vary) {
  json j = c.resolved;
  for (const auto& s : sets) config::apply_override(j, s, c.file);
  for (const auto& [key, values] : vary) {
    json v = config::parse_json_text(values, fmt::format("the values of vary key {}", config::clip(key)));
    if (!v.is_array() || v.empty())
      throw config::ConfigError(c.file, {{"/sweep/vary", fmt::format("vary {}: expected a non-empty list of values",
                                                                      config::clip(key))}});
    merge_vary(j, key, std::move(v));
  }
  return shared(config::parse(j, c.file));
}

py::list axes_of(const Config& c) {
  py::list l;
  for (const auto& a : c.sweep.axes) l.append(py::make_tuple(a.key, to_python(json(a.values))));
  return l;
}

// ---- Running with the GIL released -----------------------------------------

/// Runs work(stop) on a thread of its own with the GIL released while this
/// thread looks for Python signals every 50 ms: a Ctrl-C (a notebook's
/// interrupt) sets stop, the work ends early, and its KeyboardInterrupt is raised.
void run_released(const std::function<void(const std::atomic<bool>&)>& work) {
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  bool signalled = false;
  {
    py::gil_scoped_release nogil;
    std::mutex mu;
    std::condition_variable cv;
    bool done = false;
    std::thread worker([&] {
      try {
        work(stop);
      } catch (...) {
        failure = std::current_exception();
      }
      const std::lock_guard<std::mutex> lock(mu);
      done = true;
      cv.notify_one();
    });
    std::unique_lock<std::mutex> lock(mu);
    while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
      if (signalled) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        signalled = PyErr_CheckSignals() != 0;  // the exception stays pending in this thread
      }
      if (signalled) stop = true;
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (signalled) throw py::error_already_set();
  if (failure) std::rethrow_exception(failure);
}

// ---- One trial -------------------------------------------------------------

/// Keeps every trace row as the numbers trace.csv holds: the row is formatted
/// as the CSV writer formats it and read back. The writer prints the shortest
/// text that reads back to the same double, so the values are the CSV's
/// exactly, and the columns are the CSV's whatever they come to be.
class TraceRecorder final : public TraceSink {
 public:
  explicit TraceRecorder(const Workspace& ws)
      : columns_(io::trace_columns(ws.n, *ws.estimator, ws.features, !ws.seen.empty())) {}

  void row(const Trial& t) override {
    io::format_trace_row(t, row_);
    const std::string& s = row_.text();
    const char* p = s.data();
    const char* const end = p + s.size();
    std::size_t fields = 0;
    for (;;) {
      const char* comma = std::find(p, end, ',');
      double x = kNaN;  // an empty field: NaN
      if (comma != p) {
        const auto [q, ec] = std::from_chars(p, comma, x);
        if (ec != std::errc() || q != comma)
          throw std::logic_error(fmt::format("trace field '{}' is not a number", std::string_view(p, comma)));
      }
      values_.push_back(x);
      ++fields;
      if (comma == end) break;
      p = comma + 1;
    }
    if (fields != columns_.size())
      throw std::logic_error(fmt::format("a trace row of {} fields under {} columns", fields, columns_.size()));
    // The last row's depths, for the summary (what the CLI's LastRowSink keeps).
    const Workspace& w = t.workspace();
    z_ = w.z, zhat_ = w.zhat;
    clamped_ = w.estimator->clamped_estimates();
    ++rows_;
  }

  /// Column name -> array of one value per row, in the CSV's column order.
  py::dict columns() const {
    py::dict d;
    const std::size_t n = columns_.size();
    for (std::size_t j = 0; j < n; ++j) {
      py::array_t<double> a(static_cast<py::ssize_t>(rows_));
      double* out = a.mutable_data();
      for (std::size_t r = 0; r < rows_; ++r) out[r] = values_[r * n + j];
      d[py::str(columns_[j])] = std::move(a);
    }
    return d;
  }
  const VecX& z() const { return z_; }
  const VecX& zhat() const { return zhat_; }
  long long clamped() const { return clamped_; }

 private:
  std::vector<std::string> columns_;
  io::CsvRow row_;
  std::vector<double> values_;  // row-major
  std::size_t rows_ = 0;
  VecX z_, zhat_;
  long long clamped_ = 0;
};

/// Cell `cell` of base's sweep, as `ibvs run --cell` picks it.
Config cell_of(const Config& base, long long cell) {
  if (base.sweep.axes.empty())
    throw py::value_error(fmt::format("cell={}: {} is not a sweep (it has no /sweep/vary)", cell, base.file));
  std::vector<experiment::Cell> cells = experiment::expand_sweep(base);
  if (cell < 0 || cell >= static_cast<long long>(cells.size()))
    throw py::index_error(fmt::format("cell={}: {} has {} cells (0 to {})", cell, base.file, cells.size(), cells.size() - 1));
  return std::move(cells[static_cast<std::size_t>(cell)].cfg);
}

/// What run.json records of a run, less where it came from (files, command
/// line, start time) and the resolved config (Config.resolved): the same keys
/// and values, NaN where run.json has null.
py::dict run_summary(const Config& cfg, const TrialResult& r, const TraceRecorder& rec, long long trial,
                     long long cell, double wall_s) {
  std::vector<double> z, zhat, pct;
  for (Eigen::Index i = 0; i < rec.z().size(); ++i) {
    z.push_back(rec.z()[i]);
    zhat.push_back(rec.zhat()[i]);
    pct.push_back(100.0 * std::abs(rec.zhat()[i] - rec.z()[i]) / rec.z()[i]);
  }
  py::dict points;
  points["z"] = array_of(z);
  points["zhat"] = array_of(zhat);
  points["depth_error_pct"] = array_of(pct);
  py::dict d;
  d["kind"] = "run";
  d["name"] = cfg.name;
  d["status"] = std::string(to_string(r.status));
  d["reason"] = r.reason;
  d["iterations"] = r.iterations;
  d["rows"] = r.rows;
  d["dt"] = cfg.control.dt;
  d["simulated_time_s"] = r.iterations * cfg.control.dt;
  d["final_error_norm"] = r.final_error_norm;
  d["final_error_norm_px"] = r.final_error_norm_px;
  d["final_true_error_norm_px"] = r.final_true_error_norm_px;
  d["depth_error_pct_mean"] = r.depth_error_pct_mean;
  d["depth_error_pct_max"] = r.depth_error_pct_max;
  d["path_length_m"] = r.path_length;
  d["points"] = points;
  d["estimator"] = cfg.estimator_type;
  d["features"] = std::string(cfg.features->family());
  d["estimates_at_clamp"] = rec.clamped();
  if (cfg.occlusion.enabled()) {
    py::dict o;
    o["hidden_point_frames"] = r.hidden_point_frames;
    o["blind_rows"] = r.blind_rows;
    d["occlusion"] = o;
  }
  d["seed"] = cfg.seed;
  d["trial"] = trial >= 0 ? py::object(py::int_(trial)) : py::object(py::none());
  d["cell"] = cell >= 0 ? py::object(py::int_(cell)) : py::object(py::none());
  d["config"] = cfg.file;
  d["config_hash"] = experiment::config_hash(cfg.resolved);
  d["ibvs_version"] = app::version();
  d["wall_time_s"] = wall_s;
  return d;
}

/// `ibvs run CONFIG [--trial K [--cell C]]` into memory: {"trace": columns, "summary": dict}.
py::dict run_one_trial(const ConfigPtr& base, long long trial, long long cell, bool allow_large) {
  if (cell >= 0 && trial < 0) throw py::value_error("cell=C replays a trial of sweep cell C: give trial=K too");
  if (trial > static_cast<long long>(experiment::kMaxTrialIndex))
    throw py::value_error(fmt::format("trial={}: at most {}", trial, experiment::kMaxTrialIndex));
  const Config cfg = cell >= 0 ? cell_of(*base, cell) : *base;
  check_footprint(cfg, {.threads = 1, .traces = true, .keep_trial_stats = false}, cfg.file, allow_large);
  Workspace ws(cfg);
  TraceRecorder rec(ws);
  TrialResult r;
  double wall = 0;
  run_released([&](const std::atomic<bool>& stop) {
    const TrialSetup setup = trial >= 0 ? experiment::trial_setup(cfg, static_cast<std::uint64_t>(trial))
                                        : TrialSetup::nominal(cfg);
    const auto t0 = std::chrono::steady_clock::now();
    r = run_trial(cfg, ws, setup, &rec, &stop);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  py::dict out;
  out["trace"] = rec.columns();
  out["summary"] = run_summary(cfg, r, rec, trial, cell, wall);
  return out;
}

// ---- Studies -------------------------------------------------------------

/// The rows of a study as the columns of trials.csv: numbers as float64 (NaN
/// where the CSV is empty: iterations of a trial without a row, settle
/// iterations that never came), trial, cell and redraws as int64, seed as
/// uint64, status and reason as str.
class TrialsTable {
 public:
  explicit TrialsTable(experiment::Columns which) : which_(which) {
    const experiment::TrialRow r;
    visit(r, [&](std::string_view name, const auto& v, Column& c) { declare(c, name, v); });
  }

  void add(const experiment::TrialRow& r) {
    visit(r, [&](std::string_view name, const auto& v, Column& c) { put(c, name, v); });
  }

  py::dict columns() const {
    py::dict d;
    for (const Column& c : cols_) {
      py::object a;
      switch (c.kind) {
        case Kind::real: a = array_of(c.f); break;
        case Kind::integer: a = array_of(c.i); break;
        case Kind::unsigned_integer: a = array_of(c.u); break;
        case Kind::text: a = py::cast(c.s); break;  // a list; the Python half makes it an array of str
      }
      d[py::str(c.name)] = std::move(a);
    }
    return d;
  }

 private:
  enum class Kind { real, integer, unsigned_integer, text };
  struct Column {
    std::string name;
    Kind kind = Kind::real;
    std::vector<double> f;
    std::vector<std::int64_t> i;
    std::vector<std::uint64_t> u;
    std::vector<std::string> s;
  };

  template <class F>
  void visit(const experiment::TrialRow& r, F&& f) {
    std::size_t j = 0;
    experiment::for_each_field(r, [&](std::string_view name, const auto& v, experiment::Scope scope) {
      if (!which_.wanted(scope)) return;
      if (j == cols_.size()) cols_.push_back({std::string(name)});
      f(name, v, cols_[j++]);
    });
  }

  template <class T>
  static constexpr bool is_real =
      std::is_same_v<T, double> || std::is_same_v<T, std::optional<int>> ||
      std::is_same_v<T, experiment::IterationsField<const int>>;
  template <class T>
  static constexpr bool is_text = std::is_same_v<T, std::string> || std::is_same_v<T, experiment::Outcome>;

  template <class T>
  static void declare(Column& c, std::string_view name, const T&) {
    if constexpr (is_real<T>) c.kind = Kind::real;
    else if constexpr (is_text<T>) c.kind = Kind::text;
    else if constexpr (std::is_integral_v<T>) c.kind = std::is_unsigned_v<T> && name == "seed" ? Kind::unsigned_integer : Kind::integer;
    else static_assert(std::is_integral_v<T>, "a TrialRow field of a type the table does not know");
  }

  template <class T>
  static void put(Column& c, std::string_view, const T& v) {
    if constexpr (std::is_same_v<T, double>) c.f.push_back(v);
    else if constexpr (std::is_same_v<T, std::optional<int>>) c.f.push_back(v ? *v : kNaN);
    else if constexpr (std::is_same_v<T, experiment::IterationsField<const int>>) c.f.push_back(v.rows > 0 ? v.iterations : kNaN);
    else if constexpr (std::is_same_v<T, std::string>) c.s.push_back(v);
    else if constexpr (std::is_same_v<T, experiment::Outcome>) c.s.emplace_back(experiment::to_string(v));
    else if (c.kind == Kind::unsigned_integer) c.u.push_back(static_cast<std::uint64_t>(v));
    else c.i.push_back(static_cast<std::int64_t>(v));
  }

  experiment::Columns which_;
  std::vector<Column> cols_;
};

void warn(const std::string& text) {
  if (PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 2) != 0) throw py::error_already_set();
}

/// `ibvs mc` / `ibvs sweep` into memory: {"trials": columns, "summary": dict
/// (summary.json's keys, less the command line), "sweep_csv": text (sweep only)}.
py::dict run_study(const ConfigPtr& base, bool sweep, int threads, bool allow_large) {
  if (threads < 0 || threads > 4096) throw py::value_error(fmt::format("threads={}: expected 0 (every core) to 4096", threads));
  std::vector<experiment::Cell> cells;
  std::vector<const Config*> cfgs;
  if (sweep) {
    if (base->sweep.axes.empty())
      throw config::ConfigError(base->file, {{"/sweep", "nothing to vary: give vary={KEY: [V1, V2, ...]} or a sweep block"}});
    cells = experiment::expand_sweep(*base);
    for (const auto& c : cells) cfgs.push_back(&c.cfg);
  } else {
    cfgs.push_back(base.get());
    if (std::string why; base->monte_carlo.trials > 1 && !experiment::trials_can_differ(*base, &why))
      warn(fmt::format("the {} trials of {} cannot differ ({}): every row will repeat trial 0; for a study give a "
                       "start spread, e.g. set=[\"monte_carlo.initial_translation_sigma=0.01\"]",
                       base->monte_carlo.trials, base->file, why));
  }
  check_footprint(cfgs, {.threads = threads, .traces = false}, base->file, allow_large);

  experiment::JobList jobs;
  std::vector<std::uint64_t> requested;
  for (std::size_t c = 0; c < cfgs.size(); ++c) {
    requested.push_back(cfgs[c]->monte_carlo.trials);
    jobs.add(static_cast<std::uint32_t>(c), 0, cfgs[c]->monte_carlo.trials);
  }
  TrialsTable table(experiment::Columns(sweep, experiment::any_occlusion(cfgs)));
  std::vector<experiment::CellStats> stats(cfgs.size());
  experiment::EngineResult er;
  double wall = 0;
  run_released([&](const std::atomic<bool>& stop) {
    experiment::EngineOptions eo;
    eo.threads = threads;
    eo.stop = &stop;
    eo.hard_stop = &stop;
    const auto t0 = std::chrono::steady_clock::now();
    er = experiment::run_jobs(cfgs, jobs, eo, [&](std::size_t, const experiment::TrialRow& r) {
      table.add(r);  // on_row comes in list order, one call at a time
      stats[r.cell].add(r);
    });
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });

  std::uint64_t done = 0;
  for (const auto& s : stats) done += s.done();
  json j = {{"kind", sweep ? "sweep" : "monte_carlo"},
            {"ibvs_version", app::version()},
            {"name", base->name},
            {"config", base->file},
            {"config_hash", experiment::config_hash(base->resolved)},
            {"seed", base->seed},
            {"partial", done < jobs.size()},
            {"threads", er.threads},
            {"wall_time_s", wall},
            {"trials_per_second", wall > 0 ? json(static_cast<double>(done) / wall) : json(nullptr)}};
  py::dict out;
  if (!sweep) {
    j["estimator"] = base->estimator_type;
    j.update(experiment::cell_summary_json(stats[0], requested[0]));
  } else {
    const auto& axes = base->sweep.axes;
    j["trials_requested"] = jobs.size();
    j["trials_done"] = done;
    j["axes"] = json::array();
    for (const auto& a : axes) j["axes"].push_back({{"key", a.key}, {"values", a.values}});
    j["cells"] = json::array();
    std::string csv = experiment::sweep_header(axes);
    io::CsvRow row;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      experiment::format_sweep_row(c, cells[c].values, cells[c].cfg.estimator_type, stats[c], requested[c], row);
      csv += row.end();
      json values = json::object();
      for (std::size_t a = 0; a < axes.size(); ++a) values[axes[a].key] = cells[c].values[a];
      json cj = {{"cell", c}, {"values", values}, {"estimator", cells[c].cfg.estimator_type},
                 {"config_hash", experiment::config_hash(cells[c].cfg.resolved)}};
      cj.update(experiment::cell_summary_json(stats[c], requested[c]));
      j["cells"].push_back(std::move(cj));
    }
    out["sweep_csv"] = csv;
  }
  out["trials"] = table.columns();
  out["summary"] = to_python(j);
  return out;
}

}  // namespace

}  // namespace ibvs::python

PYBIND11_MODULE(_ibvs, m) {
  using namespace ibvs;
  using namespace ibvs::python;
  m.doc() = "The C++ half of the ibvs package (docs/python.md); import ibvs instead.";
  m.attr("__version__") = app::version();

  // A config error names the file and the key path; .problems lists (path, message) pairs.
  // The type lives as long as the process (never released: no decref after the interpreter is gone).
  static const py::handle config_error = py::exception<config::ConfigError>(m, "ConfigError", PyExc_ValueError).release();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const config::ConfigError& e) {
      py::list problems;
      for (const auto& d : e.items()) problems.append(py::make_tuple(d.path, d.message));
      py::object inst = py::reinterpret_borrow<py::object>(config_error)(e.what());
      inst.attr("file") = e.file();
      inst.attr("problems") = problems;
      PyErr_SetObject(config_error.ptr(), inst.ptr());
    }
  });

  py::class_<Config, std::shared_ptr<Config>>(m, "Config", "A checked experiment config (ibvs.load makes one).")
      .def_property_readonly("name", [](const Config& c) { return c.name; })
      .def_property_readonly("file", [](const Config& c) { return c.file; }, "Where it was read from, for messages")
      .def_property_readonly("seed", [](const Config& c) { return c.seed; })
      .def_property_readonly("estimator", [](const Config& c) { return c.estimator_type; })
      .def_property_readonly("features", [](const Config& c) { return std::string(c.features->family()); })
      .def_property_readonly("trials", [](const Config& c) { return c.monte_carlo.trials; },
                             "monte_carlo.trials: the trials of an mc, or of each sweep cell")
      .def_property_readonly("max_iterations", [](const Config& c) { return c.max_iterations; })
      .def_property_readonly("dt", [](const Config& c) { return c.control.dt; })
      .def_property_readonly(
          "points",
          [](const Config& c) {
            // 3 x n, one point per column (object frame, metres), as the library holds them.
            py::array_t<double> a({py::ssize_t{3}, static_cast<py::ssize_t>(c.points.cols())},
                                  {py::ssize_t{sizeof(double)}, static_cast<py::ssize_t>(3 * sizeof(double))},
                                  c.points.data());
            return a;
          })
      .def_property_readonly("axes", [](const Config& c) { return axes_of(c); },
                             "The sweep's axes: (key, values) pairs, the first varying slowest")
      .def_property_readonly("resolved", [](const Config& c) { return to_python(c.resolved); },
                             "The JSON after the overrides, as checked (a new dict each time)")
      .def("__repr__", [](const Config& c) {
        return fmt::format("<ibvs.Config '{}' from {}: estimator {}, {} points, seed {}>", c.name, c.file,
                           c.estimator_type, c.points.cols(), c.seed);
      });

  m.def("load", [](const std::string& path, const std::vector<std::string>& sets) {
    return shared(config::load(path, sets));
  }, py::arg("path"), py::arg("sets"));
  m.def("parse", &parse_text, py::arg("text"), py::arg("file"), py::arg("sets"));
  m.def("with_changes", &with_changes, py::arg("config"), py::arg("sets"), py::arg("vary"));
  m.def("run", &run_one_trial, py::arg("config"), py::arg("trial"), py::arg("cell"), py::arg("allow_large"));
  m.def("study", &run_study, py::arg("config"), py::arg("sweep"), py::arg("threads"), py::arg("allow_large"));
  m.def("trace_columns", [](const ConfigPtr& c) {
    const Workspace ws(*c);
    return io::trace_columns(ws.n, *ws.estimator, ws.features, !ws.seen.empty());
  }, py::arg("config"));
  m.def(
      "trials_columns",
      [](bool with_cell, bool occlusion) { return experiment::trials_columns({with_cell, occlusion}); },
      py::arg("with_cell") = false, py::arg("occlusion") = false);
}
