#pragma once
// The one way user JSON becomes a DOM: config files, --set and --vary values,
// and any other file the tool reads back (docs/config-limits.md). Only regular
// files are read, at most kMaxJsonBytes of them; the tree is built in one SAX
// pass, in time and memory linear in the text, that stops at the first
// container nested beyond kMaxJsonDepth (a deep tree overflows the stack when
// nlohmann copies or destroys it); duplicate keys are errors; and no library
// exception text reaches the user: every failure is a JsonError naming the
// file, the line and column, and the key path.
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
enum class JsonFault {
  unreadable,     // missing, no permission, an I/O error
  not_a_file,     // a directory, a FIFO, a device, a socket
  too_large,      // beyond kMaxJsonBytes
  encoding,       // not UTF-8 text: a NUL byte, a UTF-16 or UTF-32 byte order mark
  too_deep,       // beyond kMaxJsonDepth
  syntax,         // not JSON (NaN and Infinity included)
  number_range,   // a number beyond a double
  duplicate_key,
};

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

/// Reads a regular file as JSON (comments allowed, a UTF-8 byte order mark
/// skipped): anything else (a directory, a FIFO, a device, a symbolic link to
/// one), a file larger than kMaxJsonBytes, text that is not UTF-8, nesting
/// beyond kMaxJsonDepth, a duplicate key or a number beyond a double is a
/// JsonError. Opening never blocks and at most kMaxJsonBytes + 1 bytes are read.
nlohmann::json read_json(const std::string& path);
/// A regular file's bytes, at most kMaxJsonBytes, read as read_json reads
/// (a FIFO or a device refused without blocking); `expected` names what the
/// file should be in messages ("a file of points"). Throws JsonError.
std::string read_text_file(const std::string& path, const std::string& expected);
/// The same for text already in memory; `file` names it in messages.
nlohmann::json parse_json_text(std::string_view text, const std::string& file);
/// A value given on the command line: its JSON, or nullopt when it is not JSON
/// at all (the caller takes it as a string). Too deep, a number beyond a double
/// and duplicate keys are JsonErrors whose messages start with `what`.
std::optional<nlohmann::json> parse_json_value(std::string_view text, const std::string& file,
                                               const std::string& what);

}  // namespace ibvs::config
