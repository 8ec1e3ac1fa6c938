#include "watch_canvas.hpp"

#include <fmt/format.h>

namespace ibvs::app::watch {

namespace {

void append_utf8(std::string& out, char32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

}  // namespace

int Canvas::text(int r, int c, std::string_view s, Style st, int max_c) {
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    const int len = b < 0x80 ? 1 : b < 0xE0 ? 2 : b < 0xF0 ? 3 : 4;
    char32_t cp = len == 1 ? b : b & (0x3F >> (len - 1));
    for (int j = 1; j < len && i + static_cast<std::size_t>(j) < s.size(); ++j)
      cp = (cp << 6) | (static_cast<unsigned char>(s[i + static_cast<std::size_t>(j)]) & 0x3F);
    i += static_cast<std::size_t>(len);
    if (c < max_c) put(r, c, cp, st);
    ++c;
  }
  return c;
}

std::string Canvas::render(bool color) const {
  std::string out = "\x1b[H";
  for (int r = 0; r < rows_; ++r) {
    Style cur;
    for (int c = 0; c < cols_; ++c) {
      const Cell& cell = cells_[static_cast<std::size_t>(r * cols_ + c)];
      if (color && !(cell.style == cur)) {
        out += "\x1b[0";
        if (cell.style.bold) out += ";1";
        if (cell.style.fg == kGrey) out += ";90";
        else if (cell.style.fg != kDefault) out += fmt::format(";{}", 30 + cell.style.fg);
        out += 'm';
        cur = cell.style;
      }
      append_utf8(out, cell.ch);
    }
    if (color && !(cur == Style{})) out += "\x1b[0m";
    out += "\x1b[K";
    if (r + 1 < rows_) out += "\r\n";
  }
  return out;
}

char32_t point_label(std::size_t i) {
  if (i < 10) return U'0' + static_cast<char32_t>(i);
  if (i < 36) return U'a' + static_cast<char32_t>(i - 10);
  return U'*';
}

void draw_box(Canvas& cv, int r0, int c0, int h, int w, const Glyphs& g, std::string_view title) {
  const Style dim{kGrey, false};
  for (int c = 1; c < w - 1; ++c) cv.put(r0, c0 + c, g.h, dim), cv.put(r0 + h - 1, c0 + c, g.h, dim);
  for (int r = 1; r < h - 1; ++r) cv.put(r0 + r, c0, g.v, dim), cv.put(r0 + r, c0 + w - 1, g.v, dim);
  cv.put(r0, c0, g.tl, dim), cv.put(r0, c0 + w - 1, g.tr, dim);
  cv.put(r0 + h - 1, c0, g.bl, dim), cv.put(r0 + h - 1, c0 + w - 1, g.br, dim);
  cv.text(r0, c0 + 2, fmt::format(" {} ", title), dim, c0 + w - 2);
}

}  // namespace ibvs::app::watch
