#include "ibvs/config/keys.hpp"

#include <fmt/format.h>


namespace ibvs::config {

namespace {
std::string num(double x) { return fmt::format("{}", x); }
}  // namespace

std::string describe_range(const KeySpec& k) {
  const bool has_lo = k.lo > -kInf, has_hi = k.hi < kInf;
  if (has_lo && has_hi)
    return fmt::format("must be in {}{}, {}{}", k.lo_open ? '(' : '[', num(k.lo), num(k.hi),
                       k.hi_open ? ')' : ']');
  if (has_lo) return fmt::format("must be {} {}", k.lo_open ? ">" : ">=", num(k.lo));
  if (has_hi) return fmt::format("must be {} {}", k.hi_open ? "<" : "<=", num(k.hi));
  return "";
}

std::string describe_type(const KeySpec& k) {
  switch (k.kind) {
    case Kind::number: return "a number";
    case Kind::integer: return "an integer";
    case Kind::boolean: return "true or false";
    case Kind::string: {
      if (k.choices.empty()) return "a string";
      std::string s = "one of ";
      for (std::size_t i = 0; i < k.choices.size(); ++i)
        s += fmt::format("{}\"{}\"", i ? ", " : "", k.choices[i]);
      return s;
    }
    case Kind::vec3: return "an array of 3 numbers";
    case Kind::vec4: return "an array of 4 numbers";
    case Kind::pair: return "an array of 2 numbers";
    case Kind::per_point: return "a number, or an array of numbers (one per point)";
    case Kind::array_or_file: return "an array, or {\"file\": NAME}";
    case Kind::array: return "an array";
    case Kind::object: return "an object";
  }
  return "a value";
}

const KeySpec* find_key(KeyTable table, std::string_view name) {
  for (const auto& k : table)
    if (k.name == name) return &k;
  return nullptr;
}

}  // namespace ibvs::config
