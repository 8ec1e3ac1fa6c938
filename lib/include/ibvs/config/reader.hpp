#pragma once
// Reads one JSON object against its key table, recording every problem in
// Diagnostics and returning the default so that reading goes on.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/keys.hpp"
#include "ibvs/types.hpp"

namespace ibvs::config {

/// "$schema" (what editors use to find the JSON Schema) and "$comment" are
/// accepted, and ignored, in every object of a config.
inline bool is_annotation(std::string_view key) { return key == "$schema" || key == "$comment"; }

using json = nlohmann::json;

/// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The nearest candidate within a small distance, or "".
std::string nearest(std::string_view word, const std::vector<std::string>& candidates);
/// Short rendering of a JSON value for messages ("\"abc\"", "12", "an object").
std::string show(const json& v);

/// p as a point [X, Y, Z] of finite numbers in metres, its problems reported at
/// path (the whole point) or path/c (a coordinate); a coordinate in error reads
/// as 0. Returns whether p was a point.
bool read_point(const json& p, const std::string& path, Diagnostics& d, Vec3& out);

class ObjectReader {
 public:
  /// obj may be null (block absent: every key takes its default, required ones are reported).
  ObjectReader(const json* obj, std::string path, KeyTable table, Diagnostics& diag,
               std::vector<std::string> extra_allowed = {});

  double number(std::string_view key);
  long long integer(std::string_view key);
  bool boolean(std::string_view key);
  std::string string(std::string_view key);
  Vec3 vec3(std::string_view key);
  Vec4 vec4(std::string_view key);
  /// A number, or an array of numbers each in the key's range (their count is the caller's to check).
  PerPoint per_point(std::string_view key);
  /// The value as given (nullptr when absent); its checks are the caller's.
  const json* raw(std::string_view key) const;
  bool has(std::string_view key) const { return raw(key) != nullptr; }

  /// The key path of key (clipped: an unknown key may be of any length).
  std::string path_of(std::string_view key) const { return path_ + "/" + clip(key); }
  const std::string& path() const { return path_; }
  Diagnostics& diag() { return diag_; }
  /// Reports keys that are not in the table, with the nearest known one.
  void check_unknown();

 private:
  /// The table entry of key; std::logic_error when the table lacks it or gives
  /// another kind than `kind` (a bug in the caller, caught in Release builds too).
  const KeySpec& spec(std::string_view key, std::optional<Kind> kind = std::nullopt) const;
  /// The value or the default; nullptr when required and absent (reported).
  const json* value(const KeySpec& k, json& storage);
  bool check_number(const KeySpec& k, const json& v, double& out);

  const json* obj_;
  std::string path_;
  KeyTable table_;
  Diagnostics& diag_;
  std::vector<std::string> extra_allowed_;
};

}  // namespace ibvs::config
