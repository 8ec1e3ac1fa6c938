#pragma once
// CSV rows built in a reusable buffer. Doubles are written in the shortest
// form that reads back to the same double; NaN becomes an empty field.
#include <cmath>
#include <cstdint>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

namespace ibvs::io {

class CsvRow {
 public:
  void clear() {
    buf_.clear();
    first_ = true;
  }
  CsvRow& operator<<(double x) {
    sep();
    if (!std::isnan(x)) fmt::format_to(std::back_inserter(buf_), "{}", x);
    return *this;
  }
  CsvRow& operator<<(long long x) {
    sep();
    fmt::format_to(std::back_inserter(buf_), "{}", x);
    return *this;
  }
  CsvRow& operator<<(int x) { return *this << static_cast<long long>(x); }
  CsvRow& operator<<(std::uint64_t x) {
    sep();
    fmt::format_to(std::back_inserter(buf_), "{}", x);
    return *this;
  }
  /// A text field, quoted when it holds a comma, quote or newline.
  CsvRow& operator<<(std::string_view s);
  /// Ends the row with '\n' and returns its text.
  const std::string& end() {
    buf_ += '\n';
    return buf_;
  }
  const std::string& text() const { return buf_; }

 private:
  void sep() {
    if (!first_) buf_ += ',';
    first_ = false;
  }
  std::string buf_;
  bool first_ = true;
};

/// Splits one CSV record (quoted as CsvRow writes text fields) into its fields.
void split_record(const std::string& text, std::vector<std::string>& out);

}  // namespace ibvs::io
