#pragma once
// The one way user JSON becomes a DOM: config files, --set and --vary values,
// and any other file the tool reads back (docs/config-limits.md). Size and
// nesting are bounded before a tree is built (a deep tree overflows the stack
// when nlohmann copies or destroys it), duplicate keys are errors, and no
// library exception text reaches the user: every failure is a ConfigError
// naming the file, the line and column, and the key path.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "ibvs/config/diagnostics.hpp"

namespace ibvs::config {

/// Largest JSON file read, in bytes (16 MiB: about half a million points as a list).
inline constexpr std::size_t kMaxJsonBytes = std::size_t(16) << 20;
/// Most nested objects and arrays (a config needs about 6).
inline constexpr int kMaxJsonDepth = 64;

/// Why a JSON text was refused.
enum class JsonFault { unreadable, too_large, too_deep, syntax, number_range, duplicate_key };

/// A ConfigError that also says which rule was broken (for callers that take
/// a malformed --set VALUE as a plain string).
class JsonError : public ConfigError {
 public:
  JsonError(JsonFault fault, std::string file, std::vector<Diagnostic> items)
      : ConfigError(std::move(file), std::move(items)), fault_(fault) {}
  JsonFault fault() const { return fault_; }

 private:
  JsonFault fault_;
};

/// Reads a file as JSON (comments allowed), at most kMaxJsonBytes of it: a
/// directory, a device that never ends, a file too large or too deep, a
/// duplicate key or a number beyond a double is a JsonError.
nlohmann::json read_json(const std::string& path);
/// The same for text already in memory; `file` names it in messages.
nlohmann::json parse_json_text(std::string_view text, const std::string& file);
/// A value given on the command line: its JSON, or nullopt when it is not JSON
/// at all (the caller takes it as a string). Too deep, a number beyond a double
/// and duplicate keys are JsonErrors whose messages start with `what`.
std::optional<nlohmann::json> parse_json_value(std::string_view text, const std::string& file,
                                               const std::string& what);

}  // namespace ibvs::config
