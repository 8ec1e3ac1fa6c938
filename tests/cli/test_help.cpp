// The help the binary prints is the rule validation enforces: for every key
// `ibvs estimators NAME` / `ibvs keys` list, a value of the wrong type or out
// of the printed range fails `ibvs validate` naming that key, and the printed
// default passes. Also: --help with examples everywhere, and bash completion.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "support/cli.hpp"

using ibvs::test::q;
using ibvs::test::run_ibvs;
namespace fs = std::filesystem;

namespace {

const std::string kTutorial = ibvs::test::source_path("configs/visp-tutorial.json");

std::string set(const std::string& path, const std::string& value) { return " --set " + q(path + "=" + value); }

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string l;
  while (std::getline(ss, l))
    if (!l.empty()) out.push_back(l);
  return out;
}

struct Row {
  std::string path, type, def, range, help;
};

/// Rows of a --tsv listing: path, type, default, range, meaning.
std::vector<Row> tsv_rows(const std::string& text) {
  std::vector<Row> rows;
  for (const auto& l : lines(text)) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    std::string cell;
    while (std::getline(ss, cell, '\t')) f.push_back(cell);
    REQUIRE(f.size() == 5);
    rows.push_back({f[0], f[1], f[2], f[3], f[4]});
  }
  return rows;
}

/// The printed range, read back: "must be in [a, b]", "must be > a", ...
struct Range {
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false, hi_open = false;
};
Range parse_range(const std::string& s) {
  Range r;
  std::smatch m;
  static const std::regex both(R"(must be in ([\[(])(\S+), (\S+)([\])]))");
  static const std::regex one(R"(must be (>=|>|<=|<) (\S+))");
  if (std::regex_match(s, m, both)) {
    r.lo = std::stod(m[2]), r.hi = std::stod(m[3]), r.lo_open = m[1] == "(", r.hi_open = m[4] == ")";
  } else if (std::regex_match(s, m, one)) {
    const double x = std::stod(m[2]);
    if (m[1].str()[0] == '>') r.lo = x, r.lo_open = m[1] == ">";
    else r.hi = x, r.hi_open = m[1] == "<";
  } else {
    REQUIRE(s.empty());  // no other form is printed
  }
  return r;
}

std::string fmt_int(double x) {
  std::ostringstream os;
  os.precision(0);
  os << std::fixed << x;
  return os.str();
}

std::string num(double x, bool integer) {
  if (integer) return fmt_int(x);
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

}  // namespace

namespace {

/// Just outside the range: below lo (or lo itself when open), above hi likewise.
std::vector<std::string> out_of_range(const Range& r, bool integer) {
  std::vector<std::string> v;
  auto beyond = [&](double x, double dir) { return std::abs(x) > 1e15 ? x + dir * std::abs(x) : x + dir; };
  if (std::isfinite(r.lo)) v.push_back(num(r.lo_open ? r.lo : beyond(r.lo, -1), integer));
  if (std::isfinite(r.hi)) v.push_back(num(r.hi_open ? r.hi : beyond(r.hi, +1), integer));
  return v;
}

/// A value inside the range and of the right type, for required keys.
std::string valid_value(const Row& k) {
  const bool integer = k.type == "an integer";
  if (k.type == "a number" || integer) {
    const Range r = parse_range(k.range);
    double x = 1;
    if (std::isfinite(r.lo) && std::isfinite(r.hi)) x = 0.5 * (r.lo + r.hi);
    else if (std::isfinite(r.lo)) x = r.lo + 1;
    else if (std::isfinite(r.hi)) x = r.hi - 1;
    return num(integer ? std::floor(x) : x, integer);
  }
  static const std::regex first_choice("one of \"([^\"]*)\"");
  std::smatch m;
  if (std::regex_search(k.type, m, first_choice)) return "\"" + m[1].str() + "\"";
  if (k.type == "true or false") return "true";
  if (k.type == "an array of 3 numbers") return "[1, 1, 1]";
  if (k.type == "an array of 4 numbers") return "[1, 0, 0, 0]";
  return "\"x\"";
}

/// A value of another JSON type than the key's.
std::string wrong_type(const Row& k) {
  if (k.type == "a string" || k.type.rfind("one of", 0) == 0 || k.type == "true or false") return "12";
  return "\"not-a-" + std::string(k.type == "an integer" ? "integer" : "value") + "\"";
}

std::string pointer(const std::string& dotted) {
  std::string p = "/" + dotted;
  std::replace(p.begin(), p.end(), '.', '/');
  return p;
}

/// Checks the rows against `ibvs validate CONFIG BASE --set ...`. Validation
/// reports every problem at once, so each kind of bad value is set on all keys
/// in one run and every key must be named.
void check_enforced(const std::vector<Row>& rows, const std::string& base) {
  {
    const auto ok = run_ibvs("validate " + kTutorial + base);
    INFO("base: " << base << "\n" << ok.out);
    REQUIRE(ok.status == 0);
  }
  enum Batch { kWrongType, kFraction, kBelow, kAbove, kChoice, kDefault, kBatches };
  std::array<std::vector<std::pair<std::string, std::string>>, kBatches> batches;
  static const std::regex choices("one of .*");
  for (const Row& k : rows) {
    batches[kWrongType].emplace_back(k.path, wrong_type(k));
    if (k.type == "an integer") batches[kFraction].emplace_back(k.path, "1.5");
    const auto out = out_of_range(parse_range(k.range), k.type == "an integer");
    const Range r = parse_range(k.range);
    if (std::isfinite(r.lo)) batches[kBelow].emplace_back(k.path, out.front());
    if (std::isfinite(r.hi)) batches[kAbove].emplace_back(k.path, out.back());
    if (std::regex_match(k.type, choices)) batches[kChoice].emplace_back(k.path, "\"no-such-choice\"");
    if (k.def != "required" && k.def != "none") batches[kDefault].emplace_back(k.path, k.def);
  }
  for (int b = 0; b < kBatches; ++b) {
    if (batches[b].empty()) continue;
    std::string args = base;
    for (const auto& [path, value] : batches[b]) args += set(path, value);
    const auto r = run_ibvs("validate " + kTutorial + args);
    INFO("ibvs validate CONFIG" << args << "\n->\n" << r.out);
    if (b == kDefault) {
      CHECK(r.status == 0);  // every printed default is accepted
      continue;
    }
    CHECK(r.status == 2);
    for (const auto& [path, value] : batches[b]) {
      INFO("--set " << path << "=" << value);
      CHECK_THAT(r.out, Catch::Contains(pointer(path) + ":"));
    }
  }
}

/// The human listing shows every row's path, type, default and meaning.
void check_listed(const std::vector<Row>& rows, const std::string& human) {
  for (const Row& k : rows) {
    INFO(k.path);
    CHECK_THAT(human, Catch::Contains(k.path) && Catch::Contains(k.type) && Catch::Contains(k.def) &&
                          Catch::Contains(k.help) && Catch::Contains(k.range));
  }
}

ibvs::test::RunResult sh(const std::string& cmd) { return ibvs::test::run_shell(cmd); }

/// COMPREPLY of the shipped completion for the words typed so far (the last is being completed).
std::vector<std::string> complete(const std::vector<std::string>& words) {
  std::string arr = q(IBVS_BINARY);
  for (const auto& w : words) arr += " " + q(w);
  const std::string script = "source " + q(ibvs::test::source_path("share/completion/ibvs.bash")) +
                             "; COMP_WORDS=(" + arr + "); COMP_CWORD=" + std::to_string(words.size()) +
                             "; _ibvs; printf '%s\\n' \"${COMPREPLY[@]}\"";
  const auto r = sh("bash -c " + q(script));
  REQUIRE(r.status == 0);
  return lines(r.out);
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

TEST_CASE("ibvs estimators NAME prints the key table that validation enforces", "[help]") {
  const auto list = run_ibvs("estimators --names");
  REQUIRE(list.status == 0);
  const auto names = lines(list.out);
  REQUIRE(names.size() >= 4);
  const std::string listing = run_ibvs("estimators").out;
  for (const auto& name : names) {
    DYNAMIC_SECTION("estimator " << name) {
      CHECK_THAT(listing, Catch::StartsWith(name) || Catch::Contains("\n" + name + " "));
      const auto tsv = run_ibvs("estimators " + name + " --tsv");
      REQUIRE(tsv.status == 0);
      const auto rows = tsv_rows(tsv.out);
      const auto human = run_ibvs("estimators " + name);
      REQUIRE(human.status == 0);
      check_listed(rows, human.out);
      std::string base = set("estimator.type", name);
      for (const Row& k : rows)
        if (k.def == "required") base += set(k.path, valid_value(k));
      check_enforced(rows, base);
    }
  }
  const auto bad = run_ibvs("estimators nosy");
  CHECK(bad.status == 2);
  CHECK_THAT(bad.out, Catch::Contains("did you mean \"noisy\""));
}

TEST_CASE("ibvs keys prints the core tables that validation enforces", "[help]") {
  const auto tsv = run_ibvs("keys --tsv");
  REQUIRE(tsv.status == 0);
  const auto all = tsv_rows(tsv.out);
  check_listed(all, run_ibvs("keys").out);

  // Scalars of the blocks that every config has; poses (one rotation of three),
  // point generators and sweep axes have rules across keys, tested elsewhere.
  std::vector<Row> rows;
  for (const Row& k : all) {
    const std::string top = k.path.substr(0, k.path.find('.'));
    const bool scalar = k.type == "a number" || k.type == "an integer" || k.type == "a string" ||
                        k.type.rfind("one of", 0) == 0 || k.type == "true or false";
    if (scalar && (top == "camera" || top == "control" || top == "noise" || top == "seed" || top == "name" ||
                   top == "monte_carlo"))
      rows.push_back(k);
  }
  REQUIRE(rows.size() >= 15);
  check_enforced(rows, "");

  // The completion list holds every key path that --set accepts.
  const auto names = lines(run_ibvs("keys --names").out);
  for (const Row& k : all)
    if (k.path.find(".N.") == std::string::npos && k.path.rfind("estimator.", 0) != 0 && k.type != "an object") {
      INFO(k.path);
      CHECK(contains(names, k.path));
    }
}

TEST_CASE("every subcommand has --help with examples", "[help]") {
  const auto top = run_ibvs("--help");
  REQUIRE(top.status == 0);
  std::vector<std::string> subs;
  bool in = false;
  for (const auto& l : lines(top.out)) {
    if (l == "Subcommands:") in = true;
    else if (in && l.rfind("  ", 0) == 0) subs.push_back(l.substr(2, l.find(' ', 2) - 2));
  }
  REQUIRE(subs.size() >= 5);
  for (const char* want : {"run", "validate", "estimators", "keys", "init"}) CHECK(contains(subs, want));
  for (const auto& s : subs) {
    INFO(s);
    const auto r = run_ibvs(s + " --help");
    CHECK(r.status == 0);
    const bool examples = r.out.find("Examples:") != std::string::npos && r.out.find("  ibvs " + s) != std::string::npos;
    CHECK(examples);
    // No bound nobody types (the largest trial index, 2^63 - 2) in place of "non-negative".
    CHECK_THAT(r.out, !Catch::Contains("9223372036854775806"));
    // Every shipped config an example names exists.
    for (std::size_t p = r.out.find("configs/"); p != std::string::npos; p = r.out.find("configs/", p + 1)) {
      const std::string path = r.out.substr(p, r.out.find_first_of(" \n'\";,)", p) - p);  // prose punctuation ends it
      INFO(path);
      CHECK(std::filesystem::exists(ibvs::test::source_path(path)));
    }
  }
  CHECK_THAT(run_ibvs("run --help").out, Catch::Contains("--watch") && Catch::Contains("--no-color"));
}

TEST_CASE("bash completion offers subcommands, flags, --set keys, presets, estimators and choices", "[help]") {
  CHECK(contains(complete({""}), "run"));
  CHECK(contains(complete({"in"}), "init"));
  const auto flags = complete({"run", "--"});
  for (const char* f : {"--watch", "--set", "--out", "--no-color", "--force"}) CHECK(contains(flags, f));
  const auto keys = complete({"run", "x.json", "--set", "control.ga"});
  CHECK(keys == std::vector<std::string>{"control.gain="});
  CHECK(contains(complete({"validate", "x.json", "-s", "estimator."}), "estimator.type="));
  CHECK(contains(complete({"init", "--preset", ""}), "paper"));
  const auto est = complete({"estimators", ""});
  CHECK(contains(est, "noisy"));
  CHECK(est == lines(run_ibvs("estimators --names").out));
  // A flag's listed choices ({a,b} in --help): plot's --style and --format.
  CHECK(complete({"plot", "results/x", "--style", ""}) == std::vector<std::string>{"default", "paper"});
  CHECK(complete({"plot", "results/x", "--format", "p"}) == std::vector<std::string>{"png", "pdf"});  // --help order
}
