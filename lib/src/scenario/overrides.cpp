#include <algorithm>
#include <cctype>
#include <optional>
#include <vector>

#include <fmt/format.h>

#include "ibvs/scenario/config.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/json_text.hpp"

namespace ibvs::config {

void apply_override(nlohmann::json& j, std::string_view assignment, const std::string& file) {
  // The user's own text, shortened: it may be anything, of any length.
  const std::string shown =
      assignment.size() > 80 ? std::string(assignment.substr(0, 77)) + "..." : std::string(assignment);
  auto fail = [&](const std::string& msg) {
    throw ConfigError(file, {{"", fmt::format("--set {}: {}", shown, msg)}});
  };
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) fail("expected PATH=VALUE, e.g. control.gain=0.8");
  const std::string_view path = assignment.substr(0, eq);
  const std::string text(assignment.substr(eq + 1));

  // A VALUE refused as JSON (too deep, a number beyond a double) is reported at the key it sets.
  std::optional<nlohmann::json> parsed;
  try {
    parsed = parse_json_value(text, file, fmt::format("--set {}", shown));
  } catch (const ConfigError& e) {
    std::string key = "/" + std::string(path.size() > 200 ? path.substr(0, 200) : path);
    std::replace(key.begin(), key.end(), '.', '/');
    std::vector<Diagnostic> items = e.items();
    for (auto& d : items)
      if (d.path.empty()) d.path = key;
    throw ConfigError(e.file(), std::move(items));
  }
  nlohmann::json value;
  if (parsed) {
    value = std::move(*parsed);
  } else {
    value = text;  // not JSON: a plain string
    try {
      (void)value.dump();  // JSON text must be UTF-8; the parser checks files, not this
    } catch (const nlohmann::json::exception&) {
      fail("VALUE is not valid UTF-8 text");
    }
  }

  if (std::count(path.begin(), path.end(), '.') + 1 > kMaxJsonDepth)
    fail(fmt::format("the path has more than {} keys (the nesting limit for JSON input)", kMaxJsonDepth));

  nlohmann::json* node = &j;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    const std::string seg(path.substr(start, dot == std::string_view::npos ? dot : dot - start));
    if (seg.empty()) fail("empty key in the path");
    const bool last = dot == std::string_view::npos;
    if (node->is_null()) *node = nlohmann::json::object();
    if (node->is_array()) {
      if (seg.size() > 9 ||
          !std::all_of(seg.begin(), seg.end(), [](unsigned char c) { return std::isdigit(c); }))
        fail(fmt::format("\"{}\" indexes an array: expected a number", config::clip(seg)));
      const std::size_t i = std::stoul(seg);
      if (i >= node->size()) fail(fmt::format("index {} is past the end of an array of {}", i, node->size()));
      node = &(*node)[i];
    } else if (node->is_object()) {
      node = &(*node)[seg];
    } else {
      fail(fmt::format("cannot set \"{}\" inside a {}", config::clip(seg), node->type_name()));
    }
    if (last) break;
    start = dot + 1;
  }
  *node = std::move(value);
}

}  // namespace ibvs::config
