#pragma once
// A block's keys bound to the struct they fill. Each line names a key once:
// its table entry (name, type, default, range, meaning) and where its value
// goes, so adding a key is one line. Fields<T>::table() is the KeyTable that
// validation, `ibvs keys`, docs/config-reference.md and the JSON Schema read;
// read() fills a T through an ObjectReader (errors go to its Diagnostics).
//
//   using F = config::Fields<Pinhole>;
//   static const F fields{F::number("fx", &Pinhole::fx, "", "Focal length, px.", config::above(0)), ...};
#include <functional>
#include <initializer_list>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "ibvs/config/keys.hpp"
#include "ibvs/config/reader.hpp"

namespace ibvs::config {

/// Allowed range of a number, an integer or each element of a pair.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
};
inline Range above(double x) { return {x, kInf, true, false}; }        // > x
inline Range at_least(double x) { return {x, kInf, false, false}; }    // >= x
inline Range within(double lo, double hi) { return {lo, hi, false, false}; }  // [lo, hi]
inline Range within_open(double lo, double hi, bool lo_open, bool hi_open) { return {lo, hi, lo_open, hi_open}; }

/// A member of a member: via(&Config::control, &ControlParams::gain) is c.control.gain.
template <class A, class B, class M>
auto via(B A::*outer, M B::*inner) {
  return [outer, inner](A& a) -> M& { return (a.*outer).*inner; };
}

template <class T>
class Fields {
 public:
  /// Stores the key's value into t; empty for keys that the block's own code reads.
  using Store = std::function<void(ObjectReader&, const KeySpec&, T&)>;
  /// The type of the member that `at` names.
  template <class At>
  using member_t = std::remove_cvref_t<std::invoke_result_t<At, T&>>;
  struct Field {
    KeySpec spec;
    Store store;
  };

  /// extra: keys of another struct read into the same block (listed after these).
  Fields(std::initializer_list<Field> fields, KeyTable extra = {}) : fields_(fields) {
    for (const Field& f : fields_) specs_.push_back(f.spec);
    specs_.insert(specs_.end(), extra.begin(), extra.end());
  }

  KeyTable table() const { return specs_; }
  /// Every bound key of r's object into t: its value, or its default when absent.
  void read(ObjectReader& r, T& t) const {
    for (const Field& f : fields_)
      if (f.store) f.store(r, f.spec, t);
  }

  // ---- field makers: `at` is a member pointer of T or a callable T& -> M& ----

  /// A number, times scale on the way in (kDeg for a key given in degrees). With
  /// default "null" an absent or null key leaves the member as it is.
  template <class At>
  static Field number(std::string name, At at, std::string def, std::string help, Range range = {},
                      double scale = 1) {
    return {spec(std::move(name), Kind::number, std::move(def), std::move(help), range),
            [at, scale](ObjectReader& r, const KeySpec& k, T& t) {
              if (k.default_json == "null" && (!r.has(k.name) || r.raw(k.name)->is_null())) return;
              std::invoke(at, t) = r.number(k.name) * scale;
            }};
  }
  /// A number for all points or an array of one per point (config::PerPoint).
  template <class At>
  static Field per_point(std::string name, At at, std::string def, std::string help, Range range = {}) {
    return {spec(std::move(name), Kind::per_point, std::move(def), std::move(help), range),
            [at](ObjectReader& r, const KeySpec& k, T& t) { std::invoke(at, t) = r.per_point(k.name); }};
  }
  template <class At>
  static Field integer(std::string name, At at, std::string def, std::string help, Range range = {}) {
    return {spec(std::move(name), Kind::integer, std::move(def), std::move(help), range),
            [at](ObjectReader& r, const KeySpec& k, T& t) {
              using M = std::remove_reference_t<decltype(std::invoke(at, t))>;
              std::invoke(at, t) = static_cast<M>(r.integer(k.name));
            }};
  }
  template <class At>
  static Field boolean(std::string name, At at, std::string def, std::string help) {
    return {spec(std::move(name), Kind::boolean, std::move(def), std::move(help), {}),
            [at](ObjectReader& r, const KeySpec& k, T& t) { std::invoke(at, t) = r.boolean(k.name); }};
  }
  template <class At>
  static Field text(std::string name, At at, std::string def, std::string help) {
    return {spec(std::move(name), Kind::string, std::move(def), std::move(help), {}),
            [at](ObjectReader& r, const KeySpec& k, T& t) { std::invoke(at, t) = r.string(k.name); }};
  }
  template <class At>
  static Field vec3(std::string name, At at, std::string def, std::string help) {
    return {spec(std::move(name), Kind::vec3, std::move(def), std::move(help), {}),
            [at](ObjectReader& r, const KeySpec& k, T& t) { std::invoke(at, t) = r.vec3(k.name); }};
  }
  /// One of several words, each standing for a value of the member (an enum, a bool).
  template <class At>
  static Field choice(std::string name, At at, std::string def, std::string help,
                      std::vector<std::pair<std::string, member_t<At>>> words) {
    KeySpec ks = spec(std::move(name), Kind::string, std::move(def), std::move(help), {});
    for (const auto& w : words) ks.choices.push_back(w.first);
    return {std::move(ks), [at, words](ObjectReader& r, const KeySpec& k, T& t) {
              const std::string s = r.string(k.name);
              for (const auto& w : words)
                if (w.first == s) std::invoke(at, t) = w.second;
            }};
  }
  /// A key the block's own code reads (objects, arrays, keys that depend on others).
  static Field other(std::string name, Kind kind, std::string def, std::string help, Range range = {}) {
    return {spec(std::move(name), kind, std::move(def), std::move(help), range), {}};
  }

 private:
  static KeySpec spec(std::string name, Kind kind, std::string def, std::string help, Range r) {
    return KeySpec{std::move(name), kind, std::move(def), std::move(help), r.lo, r.hi, r.lo_open, r.hi_open, {}};
  }

  std::vector<Field> fields_;
  std::vector<KeySpec> specs_;
};

}  // namespace ibvs::config
