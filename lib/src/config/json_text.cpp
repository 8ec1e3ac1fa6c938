#include "ibvs/config/json_text.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <map>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

namespace ibvs::config {

namespace {

using json = nlohmann::json;

/// Problems of one kind listed in full; the rest are counted (a hostile file
/// may hold millions of them).
constexpr std::size_t kMaxListed = 20;

/// Byte offsets of the line starts, for 1-based line and column of any offset.
class Lines {
 public:
  explicit Lines(std::string_view text) {
    starts_.push_back(0);
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') starts_.push_back(i + 1);
  }
  std::size_t line(std::size_t offset) const {
    return static_cast<std::size_t>(std::upper_bound(starts_.begin(), starts_.end(), offset) - starts_.begin());
  }
  std::size_t column(std::size_t offset) const { return offset - starts_[line(offset) - 1] + 1; }
  std::string at(std::size_t offset) const { return fmt::format("line {}, column {}", line(offset), column(offset)); }

 private:
  std::vector<std::size_t> starts_;
};

/// Printable rendering of a piece of user text (a config may be any bytes).
std::string printable(std::string_view s, std::size_t max = 40) {
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < max; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? std::string(1, static_cast<char>(c)) : fmt::format("\\x{:02x}", c);
  }
  if (s.size() > max) out += "...";
  return out;
}

[[noreturn]] void refuse(JsonFault fault, const std::string& file, std::vector<Diagnostic> items) {
  throw JsonError(fault, file, std::move(items));
}

// ---------------------------------------------------------------------------
// Building the tree

/// What json::parse builds, from the parser's SAX events, plus two rules of
/// ours: no container deeper than kMaxJsonDepth (the parse stops there) and
/// duplicate keys noticed (nlohmann keeps the last one silently). Linear: each
/// event touches only the innermost open container (nlohmann's callback parser
/// scans the whole parent array at the end of every object, which is quadratic).
class TreeBuilder {
 public:
  bool null() { return put(nullptr); }
  bool boolean(bool b) { return put(b); }
  bool number_integer(json::number_integer_t v) { return put(v); }
  bool number_unsigned(json::number_unsigned_t v) { return put(v); }
  bool number_float(json::number_float_t v, const json::string_t&) { return put(v); }
  bool string(json::string_t& s) { return put(std::move(s)); }
  bool binary(json::binary_t&) { return false; }  // JSON text has none
  bool start_object(std::size_t) { return open(json::value_t::object); }
  bool start_array(std::size_t) { return open(json::value_t::array); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(json::string_t& k) {
    auto [it, fresh] = open_.back()->get_ref<json::object_t&>().try_emplace(std::move(k));
    duplicates_ = duplicates_ || !fresh;
    slot_ = &it->second;
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const json::exception& e) {
    error_position_ = position;
    error_id_ = e.id;
    error_what_ = e.what();
    return false;
  }

  json& root() { return root_; }
  bool too_deep() const { return too_deep_; }
  bool duplicates() const { return duplicates_; }
  /// The parser's error: the bytes read when it stopped (the offending byte
  /// is the last), nlohmann's exception id (406: a number beyond a double), its text.
  std::size_t error_position() const { return error_position_; }
  int error_id() const { return error_id_; }
  const std::string& error_what() const { return error_what_; }

 private:
  /// Stores v where the grammar puts it: the root, the next array element,
  /// or the value of the last key. Pointers into open_ stay valid: only the
  /// innermost open container grows.
  json* place(json&& v) {
    if (open_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    json& top = *open_.back();
    if (top.is_array()) {
      auto& a = top.get_ref<json::array_t&>();
      a.push_back(std::move(v));
      return &a.back();
    }
    *slot_ = std::move(v);
    return slot_;
  }
  bool put(json&& v) {
    place(std::move(v));
    return true;
  }
  bool open(json::value_t type) {
    if (open_.size() >= static_cast<std::size_t>(kMaxJsonDepth)) {
      too_deep_ = true;
      return false;
    }
    open_.push_back(place(json(type)));
    return true;
  }
  bool close() {
    open_.pop_back();
    return true;
  }

  json root_;
  std::vector<json*> open_;
  json* slot_ = nullptr;
  bool too_deep_ = false;
  bool duplicates_ = false;
  std::size_t error_position_ = 0;
  int error_id_ = 0;
  std::string error_what_;
};

/// Parses text into b (comments allowed); true when it is one JSON value.
bool build(std::string_view text, TreeBuilder& b) {
  return json::sax_parse(text, &b, json::input_format_t::json, /*strict=*/true, /*ignore_comments=*/true);
}

// ---------------------------------------------------------------------------
// Finding where a problem is (on the error paths only)

struct Found {
  std::size_t offset;
  std::string path;
  std::string text;       // the key or number as written
  std::size_t first = 0;  // duplicate keys: offset of the first one
};

/// One pass over the text by JSON's lexical rules (strings, escapes,
/// comments), building nothing: the first container nested beyond the limit,
/// duplicate keys, numbers beyond a double, and the key path at any offset.
/// It leaves syntax errors to the parser. Paths are built only for what it
/// reports, from keys clipped as messages show them, so the pass is linear
/// whatever the keys and the nesting.
class Walker {
 public:
  explicit Walker(std::string_view text) : t_(text) {}

  std::optional<Found> too_deep;
  std::vector<Found> duplicates, overflows;
  std::size_t more_duplicates = 0, more_overflows = 0;  // found beyond kMaxListed
  std::vector<std::pair<std::size_t, std::size_t>> overflow_spans;  // all of them: offset, length

  /// Walks the text up to offset `stop` (a token that does not end before it
  /// is left alone), or to the end, or to the first container too deep.
  void walk(std::size_t stop = std::string_view::npos) {
    const std::size_t n = std::min(stop, t_.size());
    for (std::size_t i = 0; i < n; ++i) {
      const char c = t_[i];
      if (c == '/' && i + 1 < t_.size() && t_[i + 1] == '/') {
        while (i < n && t_[i] != '\n') ++i;
      } else if (c == '/' && i + 1 < t_.size() && t_[i + 1] == '*') {
        const std::size_t end = t_.find("*/", i + 2);
        i = end == std::string_view::npos ? n : end + 1;
      } else if (c == '"') {
        std::size_t j = i + 1;
        while (j < t_.size() && t_[j] != '"') j += t_[j] == '\\' ? 2 : 1;
        if (j >= n) return;  // unterminated, or ends past stop: a problem inside the string
        if (!stack_.empty() && stack_.back().object && stack_.back().expect_key) key(i, t_.substr(i, j - i + 1));
        i = j;
      } else if (c == ',') {
        if (!stack_.empty()) {
          if (stack_.back().object) stack_.back().expect_key = true;
          else ++stack_.back().index;
        }
      } else if (c == '{' || c == '[') {
        if (stack_.size() >= static_cast<std::size_t>(kMaxJsonDepth)) {
          too_deep = Found{i, path(/*levels=*/8), std::string(1, c)};
          return;
        }
        stack_.push_back(Frame{c == '{'});
      } else if (c == '}' || c == ']') {
        if (!stack_.empty()) stack_.pop_back();
      } else if (c == '-' || (c >= '0' && c <= '9')) {
        std::size_t j = i;
        while (j < t_.size() && (std::isdigit(static_cast<unsigned char>(t_[j])) || std::strchr("+-.eE", t_[j]))) ++j;
        if (j > n) return;
        const std::string token(t_.substr(i, j - i));
        if (std::isinf(std::strtod(token.c_str(), nullptr))) {
          overflow_spans.emplace_back(i, j - i);
          if (overflows.size() < kMaxListed) overflows.push_back({i, path(), clip(token, 40)});
          else ++more_overflows;
        }
        i = j - 1;
      }
    }
  }

  /// The key path of the value at the position reached (between two keys of
  /// an object: the object's). `levels` > 0 shortens it to that many keys and "/...".
  std::string path(std::size_t levels = 0) const {
    std::string p;
    for (std::size_t k = 0; k < stack_.size(); ++k) {
      const Frame& f = stack_[k];
      if (levels && k == levels) return p + "/...";
      if (f.object && f.expect_key && k + 1 == stack_.size()) break;
      p += f.object ? "/" + f.shown_key : fmt::format("/{}", f.index);
    }
    return p;
  }

 private:
  struct Frame {
    bool object;
    bool expect_key = true;      // objects: the next string is a key
    std::string shown_key;       // objects: the last key, clipped for paths
    std::size_t index = 0;       // arrays: the current element
    std::map<std::string, std::size_t, std::less<>> keys;  // objects: key -> offset of its first time
  };

  void key(std::size_t offset, std::string_view literal) {
    Frame& f = stack_.back();
    std::string k = decode(literal);
    f.shown_key = clip(k);
    f.expect_key = false;
    const auto [it, fresh] = f.keys.try_emplace(std::move(k), offset);
    if (fresh) return;
    if (duplicates.size() < kMaxListed) duplicates.push_back({offset, path(), f.shown_key, it->second});
    else ++more_duplicates;
  }

  /// The key a string literal spells ("a\u0062" is "ab").
  static std::string decode(std::string_view literal) {
    if (literal.find('\\') == std::string_view::npos) return std::string(literal.substr(1, literal.size() - 2));
    const json k = json::parse(literal, nullptr, /*allow_exceptions=*/false);
    return k.is_string() ? k.get<std::string>() : std::string(literal);
  }

  std::string_view t_;
  std::vector<Frame> stack_;
};

std::string depth_message(const Lines& lines, std::size_t offset) {
  return fmt::format("{}: objects and arrays nested deeper than {} levels (the limit for JSON input)",
                     lines.at(offset), kMaxJsonDepth);
}

std::vector<Diagnostic> overflow_items(const Lines& lines, const Walker& w) {
  std::vector<Diagnostic> items;
  for (const auto& o : w.overflows)
    items.push_back({o.path, fmt::format("{}: number out of range: {} is beyond the largest double (about 1.8e308)",
                                         lines.at(o.offset), printable(o.text))});
  if (w.more_overflows)
    items.push_back({"", fmt::format("and {} more numbers beyond a double (not listed)", w.more_overflows)});
  if (items.empty()) items.push_back({"", "number out of range: beyond the largest double (about 1.8e308)"});
  return items;
}

std::vector<Diagnostic> duplicate_items(const Lines& lines, const Walker& w) {
  std::vector<Diagnostic> items;
  for (const auto& d : w.duplicates) {
    // On one line (a minified file), the columns tell the two apart.
    const bool same_line = lines.line(d.offset) == lines.line(d.first);
    items.push_back({d.path, fmt::format("duplicate key \"{}\" at {} (first at {}): give each key once", d.text,
                                         same_line ? lines.at(d.offset) : fmt::format("line {}", lines.line(d.offset)),
                                         same_line ? lines.at(d.first) : fmt::format("line {}", lines.line(d.first)))});
  }
  if (w.more_duplicates)
    items.push_back({"", fmt::format("and {} more duplicate keys (not listed)", w.more_duplicates)});
  if (items.empty()) items.push_back({"", "duplicate key: give each key once"});
  return items;
}

/// The parser's description of a syntax error, without its exception tag and
/// position (we give ours) and with the bytes it quotes made printable.
std::string syntax_reason(std::string what) {
  if (auto p = what.find(": syntax error"); p != std::string::npos) what = what.substr(p + 2);
  else if (auto q = what.find("] "); q != std::string::npos) what = what.substr(q + 2);
  return printable(what, 200);
}

/// NaN, Infinity and their kin, which JavaScript and Python write but JSON
/// lacks, at the token around `at`; "" when it is none of them.
std::string non_finite_literal(std::string_view t, std::size_t& at) {
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.'; };
  std::size_t start = std::min(at, t.size());
  while (start > 0 && word(t[start - 1])) --start;
  std::size_t end = start;
  while (end < t.size() && word(t[end])) ++end;
  std::string token(t.substr(start, end - start));
  std::string bare = token.substr(token.empty() || (token[0] != '-' && token[0] != '+') ? 0 : 1);
  std::transform(bare.begin(), bare.end(), bare.begin(), [](unsigned char c) { return std::tolower(c); });
  if (bare != "nan" && bare != "inf" && bare != "infinity") return "";
  at = start;
  return token;
}

/// Text that is not UTF-8 fails in nlohmann as "unexpected end of input" at
/// its first NUL byte (UTF-16 has one in every ASCII character): say what it is.
std::optional<std::string> encoding_problem(std::string_view t) {
  auto starts = [&](std::string_view bom) { return t.substr(0, bom.size()) == bom; };
  using namespace std::string_view_literals;
  struct Bom {
    std::string_view bytes, hex, name;
  };
  // UTF-32 first: its little-endian mark begins with UTF-16's.
  for (const Bom& b : {Bom{"\xFF\xFE\0\0"sv, "FF FE 00 00", "UTF-32 (little-endian)"},
                       Bom{"\0\0\xFE\xFF"sv, "00 00 FE FF", "UTF-32 (big-endian)"},
                       Bom{"\xFF\xFE"sv, "FF FE", "UTF-16 (little-endian)"},
                       Bom{"\xFE\xFF"sv, "FE FF", "UTF-16 (big-endian)"}})
    if (starts(b.bytes))
      return fmt::format("the file starts with the byte order mark of {} ({}): expected UTF-8 text; convert it "
                         "(e.g. iconv -f {} -t UTF-8)",
                         b.name, b.hex, b.name.substr(0, 6));
  const std::size_t nul = t.find('\0');
  if (nul == std::string_view::npos) return std::nullopt;
  // UTF-16 of ASCII: a NUL every other byte.
  auto is_nul = [&](std::size_t i) { return i < t.size() && t[i] == '\0'; };
  const bool utf16 = (nul >= 2 && is_nul(nul - 2) != is_nul(nul - 1)) || (is_nul(nul + 2) && !is_nul(nul + 1));
  const Lines lines(t);
  return fmt::format("a NUL byte at {}: the file is not UTF-8 text ({})", lines.at(nul),
                     utf16 ? "UTF-16?" : "binary data?");
}

/// The refusal of a text the parser stopped on.
[[noreturn]] void refuse_parse(std::string_view text, const std::string& file, const TreeBuilder& b) {
  const Lines lines(text);
  Walker w(text);
  if (b.too_deep()) {
    w.walk();
    if (w.too_deep) refuse(JsonFault::too_deep, file, {{w.too_deep->path, depth_message(lines, w.too_deep->offset)}});
    refuse(JsonFault::too_deep, file,
           {{"", fmt::format("objects and arrays nested deeper than {} levels (the limit for JSON input)",
                             kMaxJsonDepth)}});
  }
  if (b.error_id() == 406) {  // a number beyond a double: list every one
    w.walk();
    refuse(JsonFault::number_range, file, overflow_items(lines, w));
  }
  std::size_t at = std::min(b.error_position() == 0 ? 0 : b.error_position() - 1, text.size());
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
    refuse(JsonFault::syntax, file, {{"", "is empty; expected a JSON value"}});
  const std::string literal = non_finite_literal(text, at);
  w.walk(at);
  if (!literal.empty())
    refuse(JsonFault::syntax, file,
           {{w.path(), fmt::format("{}: {} is not JSON; write a number", lines.at(at), clip(literal, 40))}});
  refuse(JsonFault::syntax, file,
         {{w.path(), fmt::format("{}: malformed JSON ({})", lines.at(at), syntax_reason(b.error_what()))}});
}

[[noreturn]] void refuse_duplicates(std::string_view text, const std::string& file) {
  Walker w(text);
  w.walk();
  refuse(JsonFault::duplicate_key, file, duplicate_items(Lines(text), w));
}

}  // namespace

json parse_json_text(std::string_view text, const std::string& file) {
  if (text.size() > kMaxJsonBytes)
    refuse(JsonFault::too_large, file,
           {{"", fmt::format("{} bytes is larger than the limit of {} bytes (16 MiB) for JSON input", text.size(),
                             kMaxJsonBytes)}});
  // A UTF-8 byte order mark says nothing JSON needs: positions count from after it.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  if (auto problem = encoding_problem(text)) refuse(JsonFault::encoding, file, {{"", *problem}});
  TreeBuilder b;
  if (!build(text, b)) refuse_parse(text, file, b);
  if (b.duplicates()) refuse_duplicates(text, file);
  return std::move(b.root());
}

std::optional<json> parse_json_value(std::string_view text, const std::string& file, const std::string& what) {
  auto fail = [&](JsonFault f, const std::string& msg) -> std::optional<json> {
    refuse(f, file, {{"", fmt::format("{}: {}", what, msg)}});
  };
  if (text.size() > kMaxJsonBytes)
    return fail(JsonFault::too_large, fmt::format("VALUE is larger than {} bytes", kMaxJsonBytes));
  TreeBuilder b;
  if (!build(text, b)) {
    if (b.too_deep())
      return fail(JsonFault::too_deep, fmt::format("VALUE nests objects and arrays deeper than {} levels (the limit "
                                                   "for JSON input)", kMaxJsonDepth));
    if (b.error_id() != 406) return std::nullopt;  // not JSON: a plain string
    // The parser stops at the first number beyond a double, before it sees the
    // rest: the text is JSON only if it parses with those numbers replaced.
    Walker w(text);
    w.walk();
    std::string patched;
    std::size_t from = 0;
    for (const auto& [offset, length] : w.overflow_spans) {
      patched.append(text.substr(from, offset - from)).append("0");
      from = offset + length;
    }
    patched.append(text.substr(from));
    if (!json::accept(patched, /*ignore_comments=*/true)) return std::nullopt;
    return fail(JsonFault::number_range,
                fmt::format("number out of range: {} is beyond the largest double (about 1.8e308)",
                            printable(w.overflows.empty() ? text : std::string_view(w.overflows.front().text))));
  }
  if (b.duplicates()) {
    Walker w(text);
    w.walk();
    const std::string at = w.duplicates.empty() ? "/" : w.duplicates.front().path;
    const std::string key = w.duplicates.empty() ? "" : w.duplicates.front().text;
    return fail(JsonFault::duplicate_key, fmt::format("duplicate key \"{}\" in VALUE (at {})", key, at.empty() ? "/" : at));
  }
  return std::move(b.root());
}

// ---------------------------------------------------------------------------
// Reading a file

namespace {

/// What a file that is not a regular file is, for messages.
std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

/// The refusal of a path that is not a regular file; `link`: reached through a symbolic link.
std::string not_a_file(mode_t mode, bool link, const std::string& expected) {
  if (S_ISDIR(mode))
    return fmt::format("is {}a directory; expected {}", link ? "a symbolic link to " : "", expected);
  return fmt::format("is {}{}, not a regular file; expected {}", link ? "a symbolic link to " : "", kind_of(mode), expected);
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

std::string too_large_message(std::uintmax_t size, const std::string& expected) {
  return fmt::format("{} bytes is larger than the limit of {} bytes (16 MiB) for {}", size, kMaxJsonBytes, expected);
}

}  // namespace

json read_json(const std::string& path) { return parse_json_text(read_text_file(path, "a JSON file"), path); }

std::string read_text_file(const std::string& path, const std::string& expected) {
  auto fail = [&](JsonFault f, const std::string& msg) -> std::string { refuse(f, path, {{"", msg}}); };
  struct stat lst {};
  const bool is_link = ::lstat(path.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode);
  // stat first: a device or a FIFO is refused without being opened at all.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENOENT && is_link) return fail(JsonFault::unreadable, "cannot open: a symbolic link to a file that does not exist");
    if (err == ENOENT || err == ENOTDIR) return fail(JsonFault::unreadable, "cannot open: no such file");
    return fail(JsonFault::unreadable, fmt::format("cannot open: {}", std::strerror(err)));
  }
  if (!S_ISREG(st.st_mode)) return fail(JsonFault::not_a_file, not_a_file(st.st_mode, is_link, expected));
  // O_NONBLOCK: should the path have become a FIFO since, opening it cannot
  // block; fstat then says what was opened.
  const Fd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (fd.get() < 0)
    return fail(JsonFault::unreadable, fmt::format("cannot open the file for reading ({})", std::strerror(errno)));
  if (::fstat(fd.get(), &st) != 0)
    return fail(JsonFault::unreadable, fmt::format("cannot read the file ({})", std::strerror(errno)));
  if (!S_ISREG(st.st_mode)) return fail(JsonFault::not_a_file, not_a_file(st.st_mode, is_link, expected));
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxJsonBytes)
    return fail(JsonFault::too_large, too_large_message(static_cast<std::uintmax_t>(st.st_size), expected));
  // At most one byte past the limit, should the file grow while it is read.
  std::string text(kMaxJsonBytes + 1, '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd.get(), text.data() + got, text.size() - got);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail(JsonFault::unreadable, fmt::format("cannot read the file ({})", std::strerror(errno)));
    }
    got += static_cast<std::size_t>(n);
  }
  if (got > kMaxJsonBytes) {
    const bool known = ::fstat(fd.get(), &st) == 0;
    return fail(JsonFault::too_large, too_large_message(known ? static_cast<std::uintmax_t>(st.st_size) : got, expected));
  }
  text.resize(got);
  return text;
}

}  // namespace ibvs::config
