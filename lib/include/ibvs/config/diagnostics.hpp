#pragma once
// Config problems collected with their JSON key path, so that `ibvs validate`
// can report all of them at once.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ibvs::config {

struct Diagnostic {
  std::string path;     // JSON pointer, e.g. "/camera/fx"; "" for the whole file
  std::string message;  // what was expected and what was found
};

class Diagnostics {
 public:
  void error(std::string path, std::string message) {
    items_.push_back({std::move(path), std::move(message)});
  }
  bool empty() const { return items_.empty(); }
  const std::vector<Diagnostic>& items() const { return items_; }

 private:
  std::vector<Diagnostic> items_;
};

/// User text (a key, a value) as messages echo it: control characters as \xNN
/// (a key may hold an escape sequence for the terminal) and at most about
/// `max` bytes, cut at a character boundary and ended by "…" (a key may be
/// megabytes long).
std::string clip(std::string_view text, std::size_t max = 80);

/// Thrown when a config cannot be used; what() holds one "file: path: message" line per problem.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, std::vector<Diagnostic> items);
  const std::string& file() const { return file_; }
  const std::vector<Diagnostic>& items() const { return items_; }

 private:
  std::string file_;
  std::vector<Diagnostic> items_;
};

}  // namespace ibvs::config
