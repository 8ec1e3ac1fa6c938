#include "ibvs/config/number_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "ibvs/config/json_text.hpp"
#include "ibvs/config/reader.hpp"

namespace ibvs::config {

namespace {
bool is_number(const std::string& w, double& v) {
  char* end = nullptr;
  v = std::strtod(w.c_str(), &end);
  return end && end != w.c_str() && *end == '\0';
}
}  // namespace

std::optional<NumberFile> read_number_file(const nlohmann::json& spec, const std::string& key_path,
                                                  const std::string& config_file, std::size_t columns,
                                                  std::string_view noun, std::string_view what, Diagnostics& d) {
  for (auto it = spec.begin(); it != spec.end(); ++it)
    if (it.key() != "file" && !is_annotation(it.key()))
      d.error(key_path + "/" + clip(it.key()),
              fmt::format("unknown key (expected only \"file\" beside it, or {} as an array{})", key_path,
                          key_path == "/points" ? " or a generator" : ""));
  const nlohmann::json& f = spec.at("file");
  const std::string file_path = key_path + "/file";
  if (!f.is_string() || f.get<std::string>().empty()) {
    d.error(file_path, fmt::format("expected the name of a file of {}, found {}", noun, show(f)));
    return std::nullopt;
  }
  const std::filesystem::path given = f.get<std::string>();
  const std::filesystem::path path =
      given.is_absolute() ? given : std::filesystem::path(config_file).parent_path() / given;
  const std::string shown = path.string();
  std::string text;
  try {
    text = read_text_file(shown, fmt::format("a file of {}", noun));
  } catch (const ConfigError& e) {
    for (const auto& item : e.items()) d.error(file_path, fmt::format("{}: {}", shown, item.message));
    return std::nullopt;
  }
  NumberFile out{shown, {}};
  std::istringstream in(text);
  std::string line;
  bool first = true;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    for (char& ch : line)
      if (ch == ',' || ch == ';' || ch == '\t' || ch == '\r') ch = ' ';
    std::istringstream ss(line);
    std::vector<std::string> words;
    for (std::string w; ss >> w;) words.push_back(w);
    if (words.empty()) continue;
    std::vector<double> v(columns, 0.0);
    bool numbers = words.size() == columns;
    for (std::size_t i = 0; numbers && i < columns; ++i) numbers = is_number(words[i], v[i]) && std::isfinite(v[i]);
    if (!numbers) {
      double ignored = 0;
      const bool header = first && std::none_of(words.begin(), words.end(),
                                                [&](const std::string& w) { return is_number(w, ignored); });
      first = false;
      if (header) continue;
      d.error(file_path, fmt::format("{}: line {}: expected {}, found '{}'", shown, n, what, clip(line, 60)));
      if (d.items().size() > 20) return std::nullopt;
      continue;
    }
    first = false;
    out.rows.push_back(std::move(v));
  }
  return out;
}

}  // namespace ibvs::config
