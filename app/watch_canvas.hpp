#pragma once
// A screen of styled cells for `ibvs run --watch`: drawn into, then rendered
// whole as one string of ANSI escapes (so a frame goes out in one write), and
// the glyph sets of a UTF-8 or an ASCII terminal.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace ibvs::app::watch {

enum Color : std::uint8_t { kDefault = 0, kRed = 1, kGreen, kYellow, kBlue, kMagenta, kCyan, kWhite, kGrey = 8 };
inline constexpr std::array<Color, 6> kPointColors = {kCyan, kMagenta, kYellow, kGreen, kBlue, kRed};

struct Style {
  Color fg = kDefault;
  bool bold = false;
  bool operator==(const Style&) const = default;
};

struct Cell {
  char32_t ch = U' ';
  Style style;
};

class Canvas {
 public:
  Canvas(int cols, int rows) : cols_(cols), rows_(rows), cells_(static_cast<std::size_t>(cols * rows)) {}
  int cols() const { return cols_; }
  int rows() const { return rows_; }

  void put(int r, int c, char32_t ch, Style s = {}) {
    if (r < 0 || c < 0 || r >= rows_ || c >= cols_) return;
    cells_[static_cast<std::size_t>(r * cols_ + c)] = {ch, s};
  }
  /// Writes UTF-8 text from (r, c), one cell per code point, clipped at `max_c`;
  /// returns the column after it.
  int text(int r, int c, std::string_view s, Style st = {}, int max_c = std::numeric_limits<int>::max());
  /// Home, every row (cleared to its end), no trailing newline so nothing scrolls.
  std::string render(bool color) const;

 private:
  int cols_, rows_;
  std::vector<Cell> cells_;
};

struct Glyphs {
  char32_t h, v, tl, tr, bl, br, track, desired, bar, axis;
  std::array<char32_t, 9> level;  // empty .. full cell, for the error strip
  std::string_view dot, e_norm;
};
inline constexpr Glyphs kUnicode{U'─', U'│', U'┌', U'┐', U'└', U'┘', U'·', U'+', U'█', U'│',
                                 {U' ', U'▁', U'▂', U'▃', U'▄', U'▅', U'▆', U'▇', U'█'}, " · ", "‖e‖"};
inline constexpr Glyphs kAscii{U'-', U'|', U'+', U'+', U'+', U'+', U'.', U'+', U'#', U'|',
                               {U' ', U' ', U'.', U'.', U'o', U'o', U'O', U'#', U'#'}, " | ", "|e|"};

/// 0-9, then a-z, then '*': one cell per point.
char32_t point_label(std::size_t i);
/// A frame of h x w cells at (r0, c0) with its title in the top edge.
void draw_box(Canvas& cv, int r0, int c0, int h, int w, const Glyphs& g, std::string_view title);

}  // namespace ibvs::app::watch
