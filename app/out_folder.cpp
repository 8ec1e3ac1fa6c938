#include "out_folder.hpp"

#include <fmt/format.h>

#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/io/sha256.hpp"

namespace ibvs::app {

namespace fs = std::filesystem;

fs::path default_folder(const std::string& config, const std::string& command, const std::vector<std::string>& changes) {
  std::string name = command, raw;
  for (const auto& c : changes) {
    name += '+';
    for (char ch : c) {
      const bool plain = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                         ch == '.' || ch == '_' || ch == '=' || ch == ',' || ch == '-';
      name += plain ? ch : '_';
    }
    raw += c + '\n';
  }
  if (name.size() > 80) name = command + "+set-" + io::sha256_hex(raw).substr(0, 12);
  const std::string stem = fs::path(config).stem().string();
  return fs::path("results") / (stem.empty() ? std::string("config") : stem) / name;
}

fs::path replay_folder(const fs::path& study, long long trial, long long cell) {
  const std::string file = experiment::trace_name(static_cast<std::uint32_t>(cell < 0 ? 0 : cell),
                                                  static_cast<std::uint64_t>(trial), cell >= 0);
  return study / fs::path(file).stem();  // the name its trace has in the study's traces/, without .csv
}

}  // namespace ibvs::app
