#include "ibvs/experiment/planning/shard.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <functional>
#include <stdexcept>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/io/sha256.hpp"

#include <fmt/format.h>

#include "ibvs/io/atomic_file.hpp"
#include "ibvs/experiment/records/summary.hpp"

namespace ibvs::experiment {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {
constexpr const char* kFormat = "ibvs-run-manifest/1";
constexpr const char* kPartition = "position p = offset(cell) + trial in output order; shard K of N holds p mod N == K";

bool read_u64(std::string_view s, std::uint64_t& v) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size() && !s.empty();
}
}  // namespace

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  if (slash == std::string::npos || !read_u64(std::string_view(text).substr(0, slash), s.index) ||
      !read_u64(std::string_view(text).substr(slash + 1), s.count))
    throw config::ConfigError("--shard", {{"", fmt::format("expected K/N, e.g. 0/4, got '{}'", text)}});
  if (s.count == 0 || s.index >= s.count)
    throw config::ConfigError("--shard", {{"", fmt::format("expected 0 <= K < N, got {}/{}", s.index, s.count)}});
  return s;
}

std::string to_string(const Shard& s) { return fmt::format("{}/{}", s.index, s.count); }

Plan::Plan(std::vector<std::uint64_t> trials_per_cell, Shard shard)
    : trials_(std::move(trials_per_cell)), offsets_{0}, shard_(shard) {
  for (auto n : trials_) offsets_.push_back(offsets_.back() + n);
}

std::uint64_t Plan::size() const {
  const std::uint64_t t = total(), k = shard_.index, n = shard_.count;
  return t > k ? (t - k + n - 1) / n : 0;
}

Job Plan::job(std::uint64_t local) const {
  const std::uint64_t g = local * shard_.count + shard_.index;
  const auto c = static_cast<std::size_t>(std::upper_bound(offsets_.begin(), offsets_.end(), g) - offsets_.begin()) - 1;
  return {static_cast<std::uint32_t>(c), g - offsets_[c]};
}

std::optional<std::uint64_t> Plan::local_of(std::uint32_t cell, std::uint64_t trial) const {
  if (cell >= trials_.size() || trial >= trials_[cell]) return std::nullopt;
  const std::uint64_t g = offsets_[cell] + trial;
  if (g % shard_.count != shard_.index) return std::nullopt;
  return g / shard_.count;
}

JobList Plan::jobs(std::uint64_t first, std::uint64_t last) const {
  JobList list;
  append_jobs(list, first, last);
  return list;
}

void Plan::append_jobs(JobList& list, std::uint64_t first, std::uint64_t last) const {
  last = std::min(last, size());
  if (shard_.whole()) {  // whole cells at a time
    for (std::uint64_t g = first; g < last;) {
      const Job j = job(g);
      const std::uint64_t end = std::min(last, offsets_[j.cell + 1]);
      list.add(j.cell, j.trial, j.trial + (end - g));
      g = end;
    }
    return;
  }
  for (std::uint64_t i = first; i < last; ++i) {
    const Job j = job(i);
    list.add(j.cell, j.trial, j.trial + 1);
  }
}

json Plan::trial_ranges() const {
  json out = json::array();
  const std::uint64_t n = shard_.count, k = shard_.index;
  for (std::size_t c = 0; c < trials_.size(); ++c) {
    const std::uint64_t off = offsets_[c];
    const std::uint64_t first = (k + n - off % n) % n;  // first trial whose position is k mod n
    const std::uint64_t count = first < trials_[c] ? (trials_[c] - first + n - 1) / n : 0;
    out.push_back({{"cell", c}, {"first", first}, {"step", n}, {"count", count}});
  }
  return out;
}

Manifest make_manifest(const Config& base, const std::vector<const Config*>& cells, bool sweep, Shard shard) {
  Manifest m;
  m.kind = sweep ? "sweep" : "monte_carlo";
  m.config_file = base.file;
  m.config_hash = io::config_hash(base.resolved);
  m.resolved = base.resolved;
  for (const Config* c : cells) m.trials_per_cell.push_back(c->monte_carlo.trials);
  m.shard = shard;
  return m;
}

json to_json(const Manifest& m) {
  const Plan plan(m.trials_per_cell, m.shard);
  return {{"format", kFormat},
          {"kind", m.kind},
          {"config", m.config_file},
          {"config_hash", m.config_hash},
          {"config_sha256", io::sha256_hex(m.resolved.dump())},
          {"shard", {{"index", m.shard.index}, {"count", m.shard.count}}},
          {"partition", kPartition},
          {"jobs_total", plan.total()},
          {"jobs_in_shard", plan.size()},
          {"trials_per_cell", m.trials_per_cell},
          {"trials", plan.trial_ranges()},
          {"resolved_config", m.resolved},
          {"rows", m.rows ? json{{"file", "trials.csv"},
                                 {"count", m.rows->count},
                                 {"sha256", m.rows->sha256},
                                 {"complete", m.rows->complete}}
                          : json(nullptr)}};
}

void write_manifest(const fs::path& dir, const Manifest& m) {
  io::AtomicFile f(dir / kManifestName, true);
  f.write(to_json(m).dump(2));
  f.write("\n");
  f.commit();
}

Manifest read_manifest(const fs::path& dir) {
  const fs::path p = dir / kManifestName;
  std::ifstream in(p, std::ios::binary);
  if (!in) throw io::OutputError(fmt::format("{}: cannot read it (is {} an mc or sweep output folder?)", p.string(), dir.string()));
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
  if (io::config_hash(m.resolved) != m.config_hash)
    throw bad(fmt::format("/resolved_config does not hash to /config_hash {} (it hashes to {}): the manifest was edited",
                          m.config_hash, io::config_hash(m.resolved)));
  if (j.contains("config_sha256") && j["config_sha256"] != io::sha256_hex(m.resolved.dump()))
    throw bad("/resolved_config does not match /config_sha256: the manifest was edited");
  return m;
}

std::string file_sha256(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw io::OutputError(fmt::format("cannot read {}", file.string()));
  io::Sha256 h;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) h.update({buf, static_cast<std::size_t>(in.gcount())});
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
  if (!fs::exists(trials)) return;  // said by the caller (e.g. merge: "has no trials.csv")
  const std::string got = file_sha256(trials);
  if (got != m.rows->sha256)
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
  if (fs::exists(dir / kManifestName)) return read_manifest(dir).config_hash;
  std::ifstream in(dir / "summary.json", std::ios::binary);
  if (!in) return std::nullopt;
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
