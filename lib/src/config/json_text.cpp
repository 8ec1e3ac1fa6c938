#include "ibvs/config/json_text.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include <fmt/format.h>

namespace ibvs::config {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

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

struct Found {
  std::size_t offset;
  std::string path;
  std::string text;           // the key or number as written
  std::size_t first = 0;      // duplicate keys: offset of the first one
};

/// What one pass over the text finds without building anything: the first
/// container nested beyond the limit, duplicate keys and numbers beyond a
/// double. It follows JSON's lexical rules (strings, escapes, comments) and
/// leaves syntax errors to the parser.
struct Scan {
  std::optional<Found> too_deep;
  std::vector<Found> duplicates;
  std::vector<Found> overflows;
};

struct Frame {
  bool object;
  std::string path;
  bool expect_key = true;  // objects: the next string is a key
  std::string key;         // objects: the last key
  std::size_t index = 0;   // arrays: the current element
  std::map<std::string, std::size_t, std::less<>> keys;  // objects: key -> offset
  std::string child() const { return object ? path + "/" + key : fmt::format("{}/{}", path, index); }
};

std::string decode_key(std::string_view literal) {
  if (literal.find('\\') == std::string_view::npos) return std::string(literal.substr(1, literal.size() - 2));
  const json k = json::parse(literal, nullptr, /*allow_exceptions=*/false);
  return k.is_string() ? k.get<std::string>() : std::string(literal);
}

Scan scan(std::string_view t) {
  Scan s;
  std::vector<Frame> stack;
  const std::size_t n = t.size();
  auto value_path = [&] { return stack.empty() ? std::string() : stack.back().child(); };
  for (std::size_t i = 0; i < n; ++i) {
    const char c = t[i];
    if (c == '/' && i + 1 < n && t[i + 1] == '/') {
      while (i < n && t[i] != '\n') ++i;
    } else if (c == '/' && i + 1 < n && t[i + 1] == '*') {
      const std::size_t end = t.find("*/", i + 2);
      i = end == std::string_view::npos ? n : end + 1;
    } else if (c == '"') {
      std::size_t j = i + 1;
      while (j < n && t[j] != '"') j += t[j] == '\\' ? 2 : 1;
      if (j >= n) break;  // unterminated: the parser reports it
      const std::string_view literal = t.substr(i, j - i + 1);
      if (!stack.empty() && stack.back().object && stack.back().expect_key) {
        Frame& f = stack.back();
        f.key = decode_key(literal);
        f.expect_key = false;
        if (auto it = f.keys.find(f.key); it != f.keys.end())
          s.duplicates.push_back({i, f.child(), f.key, it->second});
        else
          f.keys.emplace(f.key, i);
      }
      i = j;
    } else if (c == ',') {
      if (!stack.empty()) {
        if (stack.back().object) stack.back().expect_key = true;
        else ++stack.back().index;
      }
    } else if (c == '{' || c == '[') {
      if (stack.size() + 1 > static_cast<std::size_t>(kMaxJsonDepth)) {
        // The path of the container: its first levels are enough to find it.
        std::string path = value_path();
        std::size_t cut = 0;
        for (int level = 0; level < 8 && cut != std::string::npos; ++level) cut = path.find('/', cut + 1);
        if (cut != std::string::npos) path = path.substr(0, cut) + "/...";
        s.too_deep = Found{i, path, std::string(1, c)};
        return s;
      }
      Frame f{c == '{', value_path()};
      stack.push_back(std::move(f));
    } else if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      std::size_t j = i;
      while (j < n && (std::isdigit(static_cast<unsigned char>(t[j])) || std::strchr("+-.eE", t[j]))) ++j;
      const std::string token(t.substr(i, j - i));
      if (std::isinf(std::strtod(token.c_str(), nullptr))) s.overflows.push_back({i, value_path(), token});
      i = j - 1;
    }
  }
  return s;
}

[[noreturn]] void refuse(JsonFault fault, const std::string& file, std::vector<Diagnostic> items) {
  throw JsonError(fault, file, std::move(items));
}

std::string depth_message(const Lines& lines, const Found& f) {
  return fmt::format("{}: objects and arrays nested deeper than {} levels (the limit for JSON input)",
                     lines.at(f.offset), kMaxJsonDepth);
}

std::vector<Diagnostic> overflow_items(const Lines& lines, const Scan& s) {
  std::vector<Diagnostic> items;
  for (const auto& o : s.overflows)
    items.push_back({o.path, fmt::format("{}: number out of range: {} is beyond the largest double (about 1.8e308)",
                                         lines.at(o.offset), printable(o.text))});
  if (items.empty()) items.push_back({"", "number out of range: beyond the largest double (about 1.8e308)"});
  return items;
}

std::vector<Diagnostic> duplicate_items(const Lines& lines, const Scan& s) {
  std::vector<Diagnostic> items;
  for (const auto& d : s.duplicates)
    items.push_back({d.path, fmt::format("duplicate key \"{}\" at line {} (first at line {}): give each key once",
                                         printable(d.text), lines.line(d.offset), lines.line(d.first))});
  return items;
}

/// Thrown by the parser callback: the scan missed a container nested too deep
/// (it cannot, for text the parser accepts; this keeps the bound unconditional).
struct TooDeep {};

json parse_bounded(std::string_view text) {
  const json::parser_callback_t cb = [](int depth, json::parse_event_t ev, json&) {
    if ((ev == json::parse_event_t::object_start || ev == json::parse_event_t::array_start) && depth >= kMaxJsonDepth)
      throw TooDeep{};
    return true;
  };
  return json::parse(text, cb, /*allow_exceptions=*/true, /*ignore_comments=*/true);
}

/// The parser's description of a syntax error, without its exception tag and
/// position (we give ours) and with the bytes it quotes made printable.
std::string syntax_reason(const json::parse_error& e) {
  std::string what = e.what();
  if (auto p = what.find(": syntax error"); p != std::string::npos) what = what.substr(p + 2);
  else if (auto q = what.find("] "); q != std::string::npos) what = what.substr(q + 2);
  return printable(what, 200);
}

}  // namespace

json parse_json_text(std::string_view text, const std::string& file) {
  if (text.size() > kMaxJsonBytes)
    refuse(JsonFault::too_large, file,
           {{"", fmt::format("{} bytes is larger than the limit of {} bytes (16 MiB) for JSON input", text.size(),
                             kMaxJsonBytes)}});
  const Lines lines(text);
  const Scan s = scan(text);
  if (s.too_deep) refuse(JsonFault::too_deep, file, {{s.too_deep->path, depth_message(lines, *s.too_deep)}});
  json j;
  try {
    j = parse_bounded(text);
  } catch (const json::parse_error& e) {
    const std::size_t at = e.byte == 0 ? 0 : e.byte - 1;
    refuse(JsonFault::syntax, file, {{"", fmt::format("{}: malformed JSON ({})", lines.at(at), syntax_reason(e))}});
  } catch (const json::out_of_range&) {  // 406: a number beyond a double
    refuse(JsonFault::number_range, file, overflow_items(lines, s));
  } catch (const json::exception&) {
    refuse(JsonFault::syntax, file, {{"", "malformed JSON"}});
  } catch (const TooDeep&) {
    refuse(JsonFault::too_deep, file,
           {{"", fmt::format("objects and arrays nested deeper than {} levels (the limit for JSON input)",
                             kMaxJsonDepth)}});
  }
  if (!s.duplicates.empty()) refuse(JsonFault::duplicate_key, file, duplicate_items(lines, s));
  return j;
}

std::optional<json> parse_json_value(std::string_view text, const std::string& file, const std::string& what) {
  auto fail = [&](JsonFault f, const std::string& msg) -> std::optional<json> {
    refuse(f, file, {{"", fmt::format("{}: {}", what, msg)}});
  };
  if (text.size() > kMaxJsonBytes)
    return fail(JsonFault::too_large, fmt::format("VALUE is larger than {} bytes", kMaxJsonBytes));
  json j;
  try {
    j = parse_bounded(text);
  } catch (const json::out_of_range&) {
    // The parser stops at the first number beyond a double, before it sees the
    // rest: the text is JSON only if it parses with those numbers replaced.
    const Scan s = scan(text);
    std::string patched(text);
    for (auto o = s.overflows.rbegin(); o != s.overflows.rend(); ++o) patched.replace(o->offset, o->text.size(), "0");
    if (!json::accept(patched, /*ignore_comments=*/true)) return std::nullopt;  // not JSON: a plain string
    return fail(JsonFault::number_range,
                fmt::format("number out of range: {} is beyond the largest double (about 1.8e308)",
                            printable(s.overflows.empty() ? text : std::string_view(s.overflows.front().text))));
  } catch (const json::exception&) {
    return std::nullopt;  // not JSON: a plain string
  } catch (const TooDeep&) {
    return fail(JsonFault::too_deep,
                fmt::format("VALUE nests objects and arrays deeper than {} levels (the limit for JSON input)", kMaxJsonDepth));
  }
  const Scan s = scan(text);
  if (!s.duplicates.empty()) {
    const Found& d = s.duplicates.front();
    return fail(JsonFault::duplicate_key, fmt::format("duplicate key \"{}\" in VALUE (at {})", printable(d.text),
                                                      d.path.empty() ? "/" : d.path));
  }
  return j;
}

json read_json(const std::string& path) {
  auto fail = [&](JsonFault f, const std::string& msg) -> json { refuse(f, path, {{"", msg}}); };
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (st.type() == fs::file_type::not_found) {
    std::error_code ec2;
    if (fs::is_symlink(fs::symlink_status(path, ec2)))
      return fail(JsonFault::unreadable, "cannot open: a symbolic link to a file that does not exist");
    return fail(JsonFault::unreadable, "cannot open: no such file");
  }
  if (ec) return fail(JsonFault::unreadable, fmt::format("cannot open: {}", ec.message()));
  if (fs::is_directory(st)) return fail(JsonFault::unreadable, "is a directory; expected a JSON file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(JsonFault::unreadable, fmt::format("cannot open the file for reading ({})", std::strerror(errno)));
  // At most one byte past the limit: a device like /dev/urandom never ends.
  std::string text(kMaxJsonBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) return fail(JsonFault::unreadable, "cannot read the file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxJsonBytes) {
    const bool regular = fs::is_regular_file(st);
    const auto size = regular ? fs::file_size(path, ec) : 0;
    return fail(JsonFault::too_large,
                fmt::format("{} is larger than the limit of {} bytes (16 MiB) for a JSON file",
                            regular && !ec ? fmt::format("{} bytes", size) : std::string("the input"), kMaxJsonBytes));
  }
  return parse_json_text(text, path);
}

}  // namespace ibvs::config
