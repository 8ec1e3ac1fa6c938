#include "ibvs/config/reader.hpp"

#include <algorithm>
#include <stdexcept>
#include <cmath>
#include <optional>

#include <fmt/format.h>

namespace ibvs::config {

ConfigError::ConfigError(std::string file, std::vector<Diagnostic> items)
    : std::runtime_error([&] {
        std::string s;
        for (const auto& d : items) {
          if (!s.empty()) s += '\n';
          s += d.path.empty() ? fmt::format("{}: {}", file, d.message)
                              : fmt::format("{}: {}: {}", file, d.path, d.message);
        }
        return s;
      }()),
      file_(std::move(file)),
      items_(std::move(items)) {}

std::string clip(std::string_view text, std::size_t max) {
  std::string out;
  std::size_t i = 0;
  for (; i < text.size() && out.size() < max; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) out += fmt::format("\\x{:02x}", c);
    else out += static_cast<char>(c);
  }
  if (i == text.size()) return out;
  // Stopped inside a UTF-8 sequence: drop its first bytes too.
  auto continuation = [](char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; };
  if (continuation(text[i])) {
    while (!out.empty() && continuation(out.back())) out.pop_back();
    if (!out.empty() && static_cast<unsigned char>(out.back()) >= 0xC0) out.pop_back();
  }
  return out + "…";
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string nearest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    // The distance is at least the difference in length: a key of megabytes costs nothing.
    const std::size_t gap = word.size() > c.size() ? word.size() - c.size() : c.size() - word.size();
    if (gap >= best_d) continue;
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

std::string show(const json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return fmt::format("an array of {}", v.size());
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

bool read_point(const json& p, const std::string& path, Diagnostics& d, Vec3& out) {
  out.setZero();
  if (!p.is_array() || p.size() != 3) {
    d.error(path, fmt::format("expected [X, Y, Z] in metres, found {}", show(p)));
    return false;
  }
  bool ok = true;
  for (std::size_t c = 0; c < 3; ++c) {
    if (!p[c].is_number() || !std::isfinite(p[c].get<double>())) {
      d.error(fmt::format("{}/{}", path, c), fmt::format("expected a finite number, found {}", show(p[c])));
      ok = false;
    } else {
      out[static_cast<Eigen::Index>(c)] = p[c].get<double>();
    }
  }
  return ok;
}

ObjectReader::ObjectReader(const json* obj, std::string path, KeyTable table, Diagnostics& diag,
                           std::vector<std::string> extra_allowed)
    : obj_(obj), path_(std::move(path)), table_(table), diag_(diag),
      extra_allowed_(std::move(extra_allowed)) {
  if (obj_ && !obj_->is_object()) {
    diag_.error(path_, fmt::format("expected an object, found {}", show(*obj_)));
    obj_ = nullptr;
  }
}

const KeySpec& ObjectReader::spec(std::string_view key, std::optional<Kind> kind) const {
  // A programming error (a reader asks for a key its table lacks), but one
  // that must not become a null dereference in a Release build.
  const KeySpec* k = find_key(table_, key);
  if (!k)
    throw std::logic_error(fmt::format("config key \"{}\" is read but is not in the key table of {}", key,
                                       path_.empty() ? "the top level" : path_));
  if (kind && k->kind != *kind)
    throw std::logic_error(fmt::format("config key {} is read as {} but its table says {}", path_of(key),
                                       describe_type(KeySpec{"", *kind, "", ""}), describe_type(*k)));
  return *k;
}

const json* ObjectReader::raw(std::string_view key) const {
  if (!obj_) return nullptr;
  auto it = obj_->find(key);
  return it == obj_->end() ? nullptr : &*it;
}

const json* ObjectReader::value(const KeySpec& k, json& storage) {
  if (const json* v = raw(k.name)) return v;
  if (k.default_json.empty()) {
    diag_.error(path_of(k.name), fmt::format("missing required key (expected {})", describe_type(k)));
    return nullptr;
  }
  storage = json::parse(k.default_json);
  return storage.is_null() ? nullptr : &storage;
}

bool ObjectReader::check_number(const KeySpec& k, const json& v, double& out) {
  if (!v.is_number()) {
    diag_.error(path_of(k.name), fmt::format("expected {}, found {}", describe_type(k), show(v)));
    return false;
  }
  out = v.get<double>();
  if (!std::isfinite(out)) {
    diag_.error(path_of(k.name), "must be a finite number");
    return false;
  }
  const bool below = k.lo_open ? !(out > k.lo) : !(out >= k.lo);
  const bool above = k.hi_open ? !(out < k.hi) : !(out <= k.hi);
  if (below || above) {
    diag_.error(path_of(k.name), fmt::format("{}, found {}", describe_range(k), show(v)));
    return false;
  }
  return true;
}

double ObjectReader::number(std::string_view key) {
  const KeySpec& k = spec(key, Kind::number);
  json storage;
  const json* v = value(k, storage);
  double x = 0;
  if (v && check_number(k, *v, x)) return x;
  json d = k.default_json.empty() ? json(0.0) : json::parse(k.default_json);
  return d.is_number() ? d.get<double>() : 0.0;
}

PerPoint ObjectReader::per_point(std::string_view key) {
  const KeySpec& k = spec(key, Kind::per_point);
  json storage;
  const json* v = value(k, storage);
  PerPoint p;
  const json d = k.default_json.empty() ? json(0.0) : json::parse(k.default_json);
  p.value = d.is_number() ? d.get<double>() : 0.0;
  if (!v) return p;
  if (v->is_array() && !v->empty()) {
    for (const json& x : *v) {
      double y = 0;
      if (!check_number(k, x, y)) return PerPoint{p.value, {}};
      p.each.push_back(y);
    }
    p.value = p.each.front();
    return p;
  }
  double x = 0;
  if (v->is_array()) diag_.error(path_of(k.name), fmt::format("expected {}, found an empty array", describe_type(k)));
  else if (check_number(k, *v, x)) p.value = x;
  return p;
}

long long ObjectReader::integer(std::string_view key) {
  const KeySpec& k = spec(key, Kind::integer);
  json storage;
  const json* v = value(k, storage);
  json d = k.default_json.empty() ? json(0) : json::parse(k.default_json);
  const long long fallback = d.is_number() ? d.get<long long>() : 0;
  if (!v) return fallback;
  if (!v->is_number() || (v->is_number_float() && std::floor(v->get<double>()) != v->get<double>())) {
    diag_.error(path_of(k.name), fmt::format("expected {}, found {}", describe_type(k), show(*v)));
    return fallback;
  }
  double x = 0;
  if (!check_number(k, *v, x)) return fallback;
  return v->is_number_unsigned() ? static_cast<long long>(std::min<std::uint64_t>(
                                       v->get<std::uint64_t>(), std::uint64_t(1) << 62))
                                 : static_cast<long long>(x);
}

bool ObjectReader::boolean(std::string_view key) {
  const KeySpec& k = spec(key);
  json storage;
  const json* v = value(k, storage);
  if (v && v->is_boolean()) return v->get<bool>();
  if (v) diag_.error(path_of(k.name), fmt::format("expected true or false, found {}", show(*v)));
  return k.default_json == "true";
}

std::string ObjectReader::string(std::string_view key) {
  const KeySpec& k = spec(key);
  json storage;
  const json* v = value(k, storage);
  json d = k.default_json.empty() ? json("") : json::parse(k.default_json);
  const std::string fallback = d.is_string() ? d.get<std::string>() : "";
  if (!v) return fallback;
  if (!v->is_string()) {
    // --set parses VALUE as JSON first, so --set key=123 gives a number: say how to get text.
    const bool scalar = v->is_number() || v->is_boolean() || v->is_null();
    diag_.error(path_of(k.name), fmt::format("expected {}, found {}{}", describe_type(k), show(*v),
                                             scalar ? fmt::format(" (with --set, quote text: '{}=\"{}\"')",
                                                                  k.name, show(*v))
                                                    : ""));
    return fallback;
  }
  std::string s = v->get<std::string>();
  if (!k.choices.empty() && std::find(k.choices.begin(), k.choices.end(), s) == k.choices.end()) {
    const std::string near = nearest(s, k.choices);
    diag_.error(path_of(k.name),
                fmt::format("expected {}, found \"{}\"{}", describe_type(k), clip(s),
                            near.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", near)));
    return fallback;
  }
  return s;
}

namespace {
template <int N>
Eigen::Matrix<double, N, 1> read_vec(ObjectReader& r, const KeySpec& k, const json* v) {
  Eigen::Matrix<double, N, 1> out = Eigen::Matrix<double, N, 1>::Zero();
  if (!v) return out;
  if (!v->is_array() || v->size() != N) {
    r.diag().error(r.path_of(k.name), fmt::format("expected an array of {} numbers, found {}", N, show(*v)));
    return out;
  }
  for (int i = 0; i < N; ++i) {
    const json& e = (*v)[static_cast<std::size_t>(i)];
    if (!e.is_number() || !std::isfinite(e.get<double>())) {
      r.diag().error(r.path_of(k.name) + fmt::format("/{}", i),
                     fmt::format("expected a finite number, found {}", show(e)));
      continue;
    }
    out[i] = e.get<double>();
  }
  return out;
}
}  // namespace

Vec3 ObjectReader::vec3(std::string_view key) {
  const KeySpec& k = spec(key);
  json storage;
  return read_vec<3>(*this, k, value(k, storage));
}

Vec4 ObjectReader::vec4(std::string_view key) {
  const KeySpec& k = spec(key);
  json storage;
  return read_vec<4>(*this, k, value(k, storage));
}

void ObjectReader::check_unknown() {
  if (!obj_) return;
  std::vector<std::string> known;
  for (const auto& k : table_) known.push_back(k.name);
  known.insert(known.end(), extra_allowed_.begin(), extra_allowed_.end());
  for (const auto& [key, _] : obj_->items()) {
    if (std::find(known.begin(), known.end(), key) != known.end() || is_annotation(key)) continue;
    const std::string near = nearest(key, known);
    diag_.error(path_of(key), near.empty() ? "unknown key"
                                           : fmt::format("unknown key (did you mean \"{}\"?)", near));
  }
}

}  // namespace ibvs::config
