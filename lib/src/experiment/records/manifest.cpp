#include "ibvs/experiment/records/manifest.hpp"

#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/experiment/records/summary.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/io/dir.hpp"
#include "ibvs/io/sha256.hpp"

namespace ibvs::experiment {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {
constexpr const char* kFormat = "ibvs-run-manifest/1";
}  // namespace

Manifest make_manifest(const Config& base, const std::vector<const Config*>& cells, bool sweep, Shard shard) {
  Manifest m;
  m.kind = sweep ? "sweep" : "monte_carlo";
  m.config_file = base.file;
  m.config_hash = experiment::config_hash(base.resolved);
  m.resolved = base.resolved;
  for (const Config* c : cells) m.trials_per_cell.push_back(c->monte_carlo.trials);
  m.shard = shard;
  return m;
}

namespace {

/// The digest that seals a manifest: of its JSON without the seal itself.
std::string seal_of(json j) {
  j.erase("manifest_sha256");
  return io::sha256_hex(j.dump());
}

}  // namespace

json to_json(const Manifest& m) {
  const Plan plan(m.trials_per_cell, m.shard);
  json j = {{"format", kFormat},
          {"kind", m.kind},
          {"config", m.config_file},
          {"config_hash", m.config_hash},
          {"config_sha256", io::sha256_hex(m.resolved.dump())},
          {"shard", {{"index", m.shard.index}, {"count", m.shard.count}}},
          {"partition", kPartitionRule},
          {"jobs_total", plan.total()},
          {"jobs_in_shard", plan.size()},
          {"trials_per_cell", m.trials_per_cell},
          {"trials", plan.trial_ranges()},
          {"resolved_config", m.resolved},
          {"traces", m.traces},
          {"rows", m.rows ? json{{"file", "trials.csv"},
                                 {"count", m.rows->count},
                                 {"sha256", m.rows->sha256},
                                 {"complete", m.rows->complete}}
                          : json(nullptr)}};
  j["manifest_sha256"] = seal_of(j);
  return j;
}

void write_manifest(const fs::path& dir, const Manifest& m) {
  io::AtomicFile f(io::Dir::open(dir), kManifestName, true);
  f.write(to_json(m).dump(2));
  f.write("\n");
  f.commit();
}

Manifest read_manifest(const fs::path& dir) {
  const fs::path p = dir / kManifestName;
  if (io::entry_type(p).empty())
    throw io::OutputError(fmt::format("{}: cannot read it (is {} an mc or sweep output folder?)", p.string(), dir.string()));
  { io::InputFile check(p); }  // a regular file, not a link, a FIFO or a device
  json j;
  try {
    j = config::read_json(p.string());  // the limits of every user JSON (config/json_text.hpp)
  } catch (const config::ConfigError& e) {
    throw io::OutputError(e.what());
  }
  auto bad = [&](const std::string& what) {
    return io::OutputError(fmt::format("{}: {}", p.string(), what));
  };
  if (j.is_discarded() || !j.is_object()) throw bad("not JSON");
  if (j.value("format", "") != kFormat) throw bad(fmt::format("format is not {}", kFormat));
  Manifest m;
  try {
    m.kind = j.at("kind").get<std::string>();
    m.config_file = j.at("config").get<std::string>();
    m.config_hash = j.at("config_hash").get<std::string>();
    m.resolved = j.at("resolved_config");
    m.trials_per_cell = j.at("trials_per_cell").get<std::vector<std::uint64_t>>();
    m.shard.index = j.at("shard").at("index").get<std::uint64_t>();
    m.shard.count = j.at("shard").at("count").get<std::uint64_t>();
    m.traces = j.value("traces", false);
    if (j.contains("rows") && !j["rows"].is_null())
      m.rows = RowsRecord{j["rows"].at("count").get<std::uint64_t>(), j["rows"].at("sha256").get<std::string>(),
                          j["rows"].at("complete").get<bool>()};
  } catch (const json::exception& e) {
    throw bad(fmt::format("missing or wrong field ({})", e.what()));
  }
  if (m.kind != "monte_carlo" && m.kind != "sweep") throw bad(fmt::format("/kind: unknown '{}'", m.kind));
  if (m.shard.count == 0 || m.shard.index >= m.shard.count)
    throw bad(fmt::format("/shard: expected 0 <= index < count, got {}/{}", m.shard.index, m.shard.count));
  if (m.trials_per_cell.empty()) throw bad("/trials_per_cell: empty");
  // An edited resolved_config no longer hashes to what the rows were made with.
  if (experiment::config_hash(m.resolved) != m.config_hash)
    throw bad(fmt::format("/resolved_config does not hash to /config_hash {} (it hashes to {}): the manifest was edited",
                          m.config_hash, experiment::config_hash(m.resolved)));
  if (j.contains("config_sha256") && j["config_sha256"] != io::sha256_hex(m.resolved.dump()))
    throw bad("/resolved_config does not match /config_sha256: the manifest was edited");
  // Every field the plan determines must be what the plan gives, and the seal must match the rest.
  const Plan plan(m.trials_per_cell, m.shard);
  const std::pair<const char*, json> derived[] = {{"jobs_total", plan.total()},
                                                  {"jobs_in_shard", plan.size()},
                                                  {"trials", plan.trial_ranges()},
                                                  {"partition", kPartitionRule}};
  for (const auto& [key, want] : derived)
    if (!j.contains(key) || j[key] != want)
      throw bad(fmt::format("/{}: {} does not match the plan of /trials_per_cell and /shard ({}): the manifest was "
                            "edited",
                            key, j.contains(key) ? j[key].dump().substr(0, 60) : "absent", want.dump().substr(0, 60)));
  if (!j.contains("manifest_sha256") || !j["manifest_sha256"].is_string())
    throw bad("/manifest_sha256: absent; the manifest was written by an older ibvs or edited, so nothing in it can be "
              "trusted; run the study again");
  if (j["manifest_sha256"].get<std::string>() != seal_of(j))
    throw bad("the manifest does not match its /manifest_sha256: a field was edited after the run (a row count, "
              "/rows/complete, a shard range); refusing it");
  return m;
}

std::string file_sha256(const fs::path& file) {
  io::InputFile in(file);
  io::Sha256 h;
  char buf[1 << 16];
  std::size_t n;
  while ((n = in.read(buf, sizeof buf)) > 0) h.update({buf, n});
  return h.hex();
}

void verify_rows(const fs::path& dir, const Manifest& m, bool require) {
  const fs::path trials = dir / "trials.csv";
  if (!m.rows) {
    if (require)
      throw io::OutputError(fmt::format("{}/{}: records no digest of trials.csv (the run was killed before it "
                                        "committed its rows, or an older ibvs wrote it)",
                                        dir.string(), kManifestName));
    return;
  }
  if (io::entry_type(trials).empty()) return;  // said by the caller (e.g. merge: "has no trials.csv")
  const std::string got = file_sha256(trials);
  if (got != m.rows->sha256 || count_rows(trials) != m.rows->count)
    throw io::OutputError(fmt::format("{}: its SHA-256 is {}, but {} records {} for the {} rows the run wrote: the "
                                      "file was changed after the run (a row edited, added or removed); refusing it",
                                      trials.string(), got, kManifestName, m.rows->sha256, m.rows->count));
}

std::optional<std::string> first_difference(const json& a, const json& b, const std::string& an, const std::string& bn) {
  std::optional<std::string> out;
  const auto show = [](const json* v) { return v ? v->dump() : std::string("absent"); };
  std::function<void(const json*, const json*, const std::string&)> walk = [&](const json* x, const json* y,
                                                                              const std::string& at) {
    if (out) return;
    if (x && y && x->is_object() && y->is_object()) {
      std::vector<std::string> keys;
      for (auto it = x->begin(); it != x->end(); ++it) keys.push_back(it.key());
      for (auto it = y->begin(); it != y->end(); ++it)
        if (!x->contains(it.key())) keys.push_back(it.key());
      std::sort(keys.begin(), keys.end());
      for (const auto& k : keys) {
        const json* xv = x->contains(k) ? &(*x)[k] : nullptr;
        const json* yv = y->contains(k) ? &(*y)[k] : nullptr;
        walk(xv, yv, at + "/" + k);
      }
      return;
    }
    if (x && y && x->is_array() && y->is_array() && x->size() == y->size()) {
      for (std::size_t i = 0; i < x->size(); ++i) walk(&(*x)[i], &(*y)[i], fmt::format("{}/{}", at, i));
      return;
    }
    if (!x || !y || *x != *y) out = fmt::format("{}: {} in {}, {} in {}", at.empty() ? "/" : at, show(x), an, show(y), bn);
  };
  walk(&a, &b, "");
  return out;
}

std::optional<std::string> folder_config_hash(const fs::path& dir) {
  if (!io::entry_type(dir / kManifestName).empty()) return read_manifest(dir).config_hash;
  if (io::entry_type(dir / "summary.json") != "file") return std::nullopt;
  json j;
  try {
    j = config::read_json((dir / "summary.json").string());
  } catch (const config::ConfigError&) {
    return std::nullopt;
  }
  if (j.is_object() && j.contains("config_hash") && j["config_hash"].is_string()) return j["config_hash"].get<std::string>();
  return std::nullopt;
}

}  // namespace ibvs::experiment
