#include "ibvs/experiment/records/trials_csv.hpp"

#include "ibvs/scenario/config.hpp"

#include <charconv>
#include <system_error>
#include <type_traits>

namespace ibvs::experiment {

using experiment::IterationsField;
using experiment::Outcome;
using experiment::Scope;
using experiment::TrialRow;

namespace {


template <class T>
bool parse_int(const std::string& s, T& v) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size() && !s.empty();
}

bool parse_field(const std::string& s, double& v) {
  if (s.empty()) return v = TrialRow::nan, true;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size();
}
bool parse_field(const std::string& s, std::string& v) { return v = s, true; }
bool parse_field(const std::string& s, Outcome& o) {
  for (int i = 0; i < experiment::kOutcomes; ++i)
    if (experiment::to_string(static_cast<Outcome>(i)) == s) return o = static_cast<Outcome>(i), true;
  return false;
}
bool parse_field(const std::string& s, std::optional<int>& v) {
  if (s.empty()) return v.reset(), true;
  int x = 0;
  return parse_int(s, x) && (v = x, true);
}
bool parse_field(const std::string& s, IterationsField<int> f) {
  f.rows = s.empty() ? 0 : 1;
  return s.empty() || parse_int(s, f.iterations);
}
template <class T>
  requires std::is_integral_v<T>
bool parse_field(const std::string& s, T& v) {
  return parse_int(s, v);
}

void put(io::CsvRow& row, double v) { row << v; }
void put(io::CsvRow& row, const std::string& v) { row << std::string_view(v); }
void put(io::CsvRow& row, Outcome o) { row << experiment::to_string(o); }
void put(io::CsvRow& row, const std::optional<int>& v) {
  if (v) row << *v;
  else row << TrialRow::nan;
}
void put(io::CsvRow& row, IterationsField<const int> f) {
  if (f.rows > 0) row << f.iterations;
  else row << TrialRow::nan;
}
template <class T>
  requires std::is_integral_v<T>
void put(io::CsvRow& row, T v) {
  if constexpr (std::is_signed_v<T>) row << static_cast<long long>(v);
  else row << static_cast<std::uint64_t>(v);
}

}  // namespace

std::vector<std::string> trials_columns(Columns cols) {
  std::vector<std::string> c;
  const TrialRow r;
  experiment::for_each_field(r, [&](std::string_view name, const auto&, Scope s) {
    if (cols.wanted(s)) c.emplace_back(name);
  });
  return c;
}

std::string trials_header(Columns cols) {
  io::CsvRow row;
  for (const auto& name : trials_columns(cols)) row << std::string_view(name);
  return row.end();
}

void format_trial_row(const TrialRow& r, io::CsvRow& row, Columns cols) {
  row.clear();
  experiment::for_each_field(r, [&](std::string_view, const auto& v, Scope s) {
    if (cols.wanted(s)) put(row, v);
  });
}

bool parse_trial_row(const std::vector<std::string>& fields, Columns cols, TrialRow& r) {
  r = TrialRow{};
  std::size_t i = 0;
  bool ok = true;
  experiment::for_each_field(r, [&](std::string_view, auto&& v, Scope s) {
    if (!cols.wanted(s)) return;
    ok = ok && i < fields.size() && parse_field(fields[i], v);
    ++i;
  });
  return ok && i == fields.size();
}

bool any_occlusion(std::span<const Config* const> cells) {
  for (const Config* c : cells)
    if (c->occlusion.enabled()) return true;
  return false;
}

}  // namespace ibvs::experiment
