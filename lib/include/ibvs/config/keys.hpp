#pragma once
// Key tables: every config key with its type, default, range and meaning.
// The same table drives validation, `ibvs keys` / `ibvs estimators NAME`, the
// config reference and the JSON Schema, so they cannot disagree. Tables are
// written as Fields (config/fields.hpp), which bind each key to its member.
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ibvs::config {

/// pair: [a, b], two finite numbers, the range applying to each.
/// per_point: a number or an array of one per point; array_or_file: an array, or {"file": NAME} (config/number_file.hpp).
enum class Kind { number, integer, boolean, string, vec3, vec4, pair, array, object, per_point, array_or_file };

/// A number for every point, or one each (Kind::per_point: `2.0` or `[1.8, 2.1, 2.0, 1.9]`).
struct PerPoint {
  double value = 0;
  std::vector<double> each;  // empty: every point takes `value`
  double operator[](long i) const { return each.empty() ? value : each[static_cast<std::size_t>(i)]; }
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct KeySpec {
  std::string name;
  Kind kind;
  std::string default_json;  // "" = required
  std::string help;
  double lo = -kInf;  // allowed range, for numbers and integers
  double hi = kInf;
  bool lo_open = false;  // lo itself not allowed
  bool hi_open = false;
  std::vector<std::string> choices;  // allowed values of a string
};

using KeyTable = std::span<const KeySpec>;

/// "number > 0", "integer in [1, 100000]", "one of \"a\", \"b\"", ...
std::string describe_type(const KeySpec& k);
/// "must be > 0" style text for the range, empty when unbounded.
std::string describe_range(const KeySpec& k);
const KeySpec* find_key(KeyTable table, std::string_view name);

/// A named block of the config and its keys (e.g. "/camera").
struct Block {
  std::string path;
  std::string help;
  KeyTable keys;
};
// The blocks themselves: scenario/blocks.hpp (core_blocks) and each
// estimator's keys() (estimation/registry.hpp).

}  // namespace ibvs::config
