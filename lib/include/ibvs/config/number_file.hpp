#pragma once
// A file of numbers, one record per line, named by {"file": "..."} in a
// config: CSV or whitespace, '#' comments, an optional header line, the path
// relative to the config's folder. Problems are reported at key_path, naming
// the file and the line.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/config/diagnostics.hpp"

namespace ibvs::config {

/// The records of the file that spec ({"file": NAME}, nothing else) names: each
/// exactly `columns` finite numbers. Messages call it "a file of `noun`" and a
/// record "`what`" ("three finite numbers X Y Z (metres)"). Nullopt, with the
/// problems reported, when the file cannot be read; records in error are
/// reported and left out.
struct NumberFile {
  std::string shown;  // the path as opened (relative to the config's folder)
  std::vector<std::vector<double>> rows;
};
std::optional<NumberFile> read_number_file(const nlohmann::json& spec, const std::string& key_path,
                                                  const std::string& config_file, std::size_t columns,
                                                  std::string_view noun, std::string_view what, Diagnostics& d);

}  // namespace ibvs::config
