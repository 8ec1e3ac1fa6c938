#include "ibvs/io/csv.hpp"

namespace ibvs::io {

CsvRow& CsvRow::operator<<(std::string_view s) {
  sep();
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) {
    buf_ += s;
    return *this;
  }
  buf_ += '"';
  for (char c : s) {
    if (c == '"') buf_ += '"';
    buf_ += c;
  }
  buf_ += '"';
  return *this;
}

void split_record(const std::string& text, std::vector<std::string>& out) {
  out.clear();
  out.emplace_back();
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') out.back() += '"', ++i;
      else if (c == '"') quoted = false;
      else out.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
}

}  // namespace ibvs::io
