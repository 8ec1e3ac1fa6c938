// Standard streams that are closed or full: a message that cannot
// be written never aborts the program nor changes its exit status, and a
// product that cannot be written to stdout is exit 1 with "ibvs: cannot write
// to standard output: <strerror>", for every subcommand alike.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/small_mc.hpp"

using namespace ibvs::test;
namespace fs = std::filesystem;

namespace {

const std::string kTutorial = source_path("configs/visp-tutorial.json");

/// `ibvs ARGS` with redirections of its own ("2>&-", ">/dev/full"), stdin
/// closed; out holds what it wrote on the streams left to it (stdout and
/// stderr together). The braces keep run_shell's 2>&1 from undoing ours.
RunResult ibvs_with(const std::string& args, const std::string& redirections) {
  return run_shell("{ " + q(std::string(IBVS_BINARY)) + " " + args + " </dev/null " + redirections + "; }");
}

/// Exit 1 and the one message, without library words (fmt's "cannot write to file", "error:").
void stdout_refused(const RunResult& r, const std::string& why) {
  INFO(r.out);
  CHECK(r.status == 1);
  CHECK_THAT(r.out, Catch::Contains("ibvs: cannot write to standard output: " + why) &&
                        !Catch::Contains("cannot write to file") && !Catch::Contains("error:"));
}

}  // namespace

TEST_CASE("streams: a message to a closed or full stderr never aborts", "[cli][streams]") {
  TempDir d;
  const std::string dup = d.write("dup_key.json", R"({"name": "a", "name": "b"})");
  for (const char* redirect : {"2>&-", "2>/dev/full"}) {
    INFO(redirect);
    CHECK(ibvs_with("validate " + q(dup), redirect).status == 2);  // was SIGABRT, 134
    CHECK(ibvs_with("frobnicate", redirect).status == 2);
  }
  // A refused output folder: the earlier result is kept, exit 2 as with a working stderr.
  fs::create_directories(d / "old");
  const std::string marker = "precious\n";
  d.write("old/trace.csv", marker);
  d.write("old/trials.csv", marker);
  const std::string mc = d.write("mc.json", kSmallMcConfig);
  for (const char* redirect : {"2>&-", "2>/dev/full"}) {
    INFO(redirect);
    CHECK(ibvs_with("run " + q(kTutorial) + " --out " + q(d / "old"), redirect).status == 2);
    CHECK(ibvs_with("mc " + q(mc) + " --out " + q(d / "old"), redirect).status == 2);
    CHECK(read_file(d / "old" / "trace.csv") == marker);
    CHECK(read_file(d / "old" / "trials.csv") == marker);
  }
  // A run that works says nothing on stderr: its status stays 0 with stderr gone.
  CHECK(ibvs_with("run " + q(kTutorial) + " -q --out " + q(d / "new"), "2>/dev/full").status == 0);
  CHECK(fs::exists(d / "new" / "run.json"));
}

TEST_CASE("streams: a product that stdout refuses is exit 1, for every subcommand", "[cli][streams]") {
  TempDir d;
  const std::string ok = d.write("ok.json", read_file(kTutorial));
  REQUIRE(run_ibvs("run " + q(ok) + " -q --out " + q(d / "res")).status == 0);
  // Small outputs stay in stdio's buffer until exit, where a failure was lost (exit 0);
  // large ones failed inside fmt::print, with its words ("error: cannot write to file").
  const std::vector<std::string> commands = {"init -", "init --list", "show " + q(d / "res"), "validate " + q(ok),
                                             "estimators", "estimators gpf", "keys", "keys --names", "--help",
                                             "--version", "show --help"};
  for (const std::string& args : commands) {
    INFO("ibvs " << args << " >/dev/full");
    stdout_refused(ibvs_with(args, ">/dev/full"), "No space left on device");
  }
  // A closed stdout is refused the same way (and no file ibvs opens takes its place).
  stdout_refused(ibvs_with("keys", ">&-"), "Bad file descriptor");
}

TEST_CASE("streams: a run whose summary stdout refuses keeps its files, exit 1", "[cli][streams]") {
  TempDir d;
  for (const char* redirect : {">/dev/full", ">&-"}) {
    INFO(redirect);
    const fs::path out = d / (redirect[1] == '/' ? "full" : "closed");
    const RunResult r = ibvs_with("run " + q(kTutorial) + " --out " + q(out), redirect);
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("ibvs: cannot write to standard output: "));
    // The trace is whole and holds rows only: no summary line landed in a file.
    const std::string trace = read_file(out / "trace.csv");
    REQUIRE(!trace.empty());
    CHECK(trace.rfind("iteration,time,", 0) == 0);
    CHECK(trace.back() == '\n');
    CHECK(trace.find("converged") == std::string::npos);
    CHECK(parse_csv(trace).size() == 193);  // header + iterations 0..191, as with a working stdout
    CHECK_THAT(read_file(out / "run.json"), Catch::StartsWith("{") && Catch::Contains("\"status\": \"converged\""));
  }
}
