#pragma once
// Test support: the folders a killed or edited run leaves, built by hand from
// a finished run's files, with the journal and the manifest's seal computed
// here from their definitions (docs/results.md): the journal's line i is
// "i HEX16", HEX16 the first 16 hex digits of the SHA-256 of the rows file up
// to and including row i; manifest_sha256 is the SHA-256 of the manifest's
// JSON (nlohmann's dump, keys sorted) without that field.
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ibvs/io/sha256.hpp"
#include "support/cli.hpp"

namespace ibvs::test {

/// Seals an edited manifest as ibvs would, so a test can change one field and
/// see what the check of that field says (not the seal's).
inline nlohmann::json sealed(nlohmann::json m) {
  m.erase("manifest_sha256");
  m["manifest_sha256"] = io::sha256_hex(m.dump());
  return m;
}

inline void write_manifest_json(const std::filesystem::path& dir, const nlohmann::json& m) {
  std::ofstream(dir / "manifest.json", std::ios::binary) << m.dump(2) << "\n";
}

/// The journal of a rows file's text: one entry per whole row (`rows` of them at most).
inline std::string journal_of(const std::string& text, std::size_t rows = std::string::npos) {
  std::string j = "ibvs-rows-journal/1\n";
  std::size_t at = text.find('\n');
  io::Sha256 h;
  h.update(text.substr(0, at + 1));
  for (std::size_t i = 1; i <= rows; ++i) {
    const std::size_t next = text.find('\n', at + 1);
    if (next == std::string::npos) break;
    h.update(text.substr(at + 1, next - at));
    j += fmt::format("{} {}\n", i, h.hex().substr(0, 16));
    at = next;
  }
  return j;
}

/// The first `rows` data rows of a trials.csv, then `extra` bytes of the next (a killed writer's file).
inline std::string cut_rows(const std::string& text, std::size_t rows, std::size_t extra) {
  std::size_t at = text.find('\n');
  for (std::size_t i = 0; i < rows; ++i) at = text.find('\n', at + 1);
  return text.substr(0, at + 1 + extra);
}

/// ref's manifest as the run wrote it when it started: no rows recorded yet (sealed).
inline void copy_start_manifest(const std::filesystem::path& ref, const std::filesystem::path& dir) {
  nlohmann::json m = nlohmann::json::parse(read_file(ref / "manifest.json"));
  m["rows"] = nullptr;
  write_manifest_json(dir, sealed(m));
}

/// ref's manifest recording `text` as the committed trials.csv of `count`
/// rows (what an interrupted run writes: complete false), sealed.
inline nlohmann::json with_rows(const std::filesystem::path& ref, const std::string& text, std::size_t count,
                                bool complete) {
  nlohmann::json m = nlohmann::json::parse(read_file(ref / "manifest.json"));
  m["rows"] = {{"file", "trials.csv"}, {"count", count}, {"sha256", io::sha256_hex(text)}, {"complete", complete}};
  return sealed(m);
}

/// The folder a run killed after `rows` rows leaves: its manifest, a temporary
/// rows file ending in part of the next row, and the journal of the rows it
/// synced (`journaled` of them; all by default).
inline void fake_killed_run(const std::filesystem::path& ref, const std::filesystem::path& dir, std::size_t rows,
                            std::size_t journaled = std::string::npos, const std::string& tmp = "trials.csv.tmp.99999") {
  std::filesystem::create_directories(dir);
  copy_start_manifest(ref, dir);
  const std::string text = cut_rows(read_file(ref / "trials.csv"), rows, 17);
  std::ofstream(dir / tmp, std::ios::binary) << text;
  std::ofstream(dir / (tmp + ".journal"), std::ios::binary) << journal_of(text, std::min(rows, journaled));
}

}  // namespace ibvs::test
