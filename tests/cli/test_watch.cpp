// `ibvs run --watch` driven on a real pseudo-terminal (tmux, script): it draws
// frames, obeys q, restores the terminal, and never changes the trace.
#include <catch2/catch.hpp>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>

#include <sys/wait.h>

#include "support/cli.hpp"
#include "support/process.hpp"

using ibvs::test::read_file;
using ibvs::test::q;
using ibvs::test::run_ibvs;
using ibvs::test::TempDir;
namespace fs = std::filesystem;

namespace {

const std::string kTutorial = ibvs::test::source_path("configs/visp-tutorial.json");

ibvs::test::RunResult sh(const std::string& cmd) { return ibvs::test::run_shell(cmd); }

/// Each poll of a tmux screen starts two processes: poll at 10 Hz.
template <class Pred>
bool wait_for(Pred pred, std::chrono::seconds limit = std::chrono::seconds(60)) {
  return ibvs::test::wait_for(pred, limit, std::chrono::milliseconds(100));
}


/// A private tmux server (its own socket), killed at scope exit.
class Tmux {
 public:
  explicit Tmux(const fs::path& socket) : sock_("tmux -S " + q(socket)) {}
  ~Tmux() { sh(sock_ + " kill-server"); }
  bool start(const std::string& cmd, int cols, int rows) {
    return sh("env -u TMUX " + sock_ + " new-session -d -x " + std::to_string(cols) + " -y " + std::to_string(rows) +
              " " + q(cmd))
               .status == 0;
  }
  std::string screen() const { return sh(sock_ + " capture-pane -p").out; }
  void keys(const std::string& k) const { sh(sock_ + " send-keys " + q(k)); }

 private:
  std::string sock_;
};

/// The iteration shown in the frame's title ("... · k 12 · ..."), -1 if none.
int frame_k(const std::string& screen) {
  static const std::regex re(R"(ibvs watch .* k (\d+) )");
  std::smatch m;
  return std::regex_search(screen, m, re) ? std::stoi(m[1]) : -1;
}

std::string unwatched_trace(const TempDir& dir, const std::string& name, const std::string& sets) {
  const auto r = run_ibvs("run " + kTutorial + " --out " + q(dir / name) + " " + sets + " -q");
  REQUIRE(r.status == 0);
  return read_file(dir / name / "trace.csv");
}

}  // namespace

TEST_CASE("watch (--watch) on a terminal draws frames, pauses, steps and quits on q with a complete trace", "[watch]") {
  TempDir dir;
  Tmux tmux(dir / "tmux.sock");
  // Converging to 1e-9 takes hundreds of iterations: at real time (25 it/s) it is still running when q comes.
  const std::string sets = "--set control.tolerance=1e-9";
  const std::string cmd = std::string("'") + IBVS_BINARY + "' run " + kTutorial + " --watch --out " + q(dir / "w") +
                          " " + sets + "; echo $? > " + q(dir / "rc.tmp") + "; stty -a > " + q(dir / "stty.after") +
                          "; mv " + q(dir / "rc.tmp") + " " + q(dir / "rc") + "; sleep 60";
  REQUIRE(tmux.start("stty -a > " + q(dir / "stty.before") + "; " + cmd, 110, 40));

  // Frames arrive and k advances.
  REQUIRE(wait_for([&] { return frame_k(tmux.screen()) >= 3; }));
  const std::string frame = tmux.screen();
  CHECK_THAT(frame, Catch::Contains("image 640x480 px") && Catch::Contains("velocity (camera frame)") &&
                        Catch::Contains("depth per point") && Catch::Contains("log scale"));
  for (const char* v : {"vx", "vy", "vz", "wx", "wy", "wz"}) CHECK_THAT(frame, Catch::Contains(v));

  // Space pauses: k stops moving; s advances it by exactly one.
  tmux.keys(" ");
  REQUIRE(wait_for([&] { return tmux.screen().find("paused") != std::string::npos; }));
  const int k_paused = frame_k(tmux.screen());
  tmux.keys("s");
  REQUIRE(wait_for([&] { return frame_k(tmux.screen()) == k_paused + 1; }, std::chrono::seconds(30)));
  CHECK_THAT(tmux.screen(), Catch::Contains("paused"));

  // + speeds up, q quits: interrupted (exit 1), the trace is committed and whole.
  tmux.keys("+");
  REQUIRE(wait_for([&] { return tmux.screen().find("x2 (50 it/s)") != std::string::npos; }, std::chrono::seconds(30)));
  tmux.keys("q");
  REQUIRE(wait_for([&] { return fs::exists(dir / "rc"); }));  // written last, after stty.after
  CHECK(read_file(dir / "rc") == "1\n");
  CHECK(read_file(dir / "stty.after") == read_file(dir / "stty.before"));  // terminal mode restored
  CHECK_THAT(tmux.screen(), Catch::Contains("interrupted after"));
  for (const auto& e : fs::directory_iterator(dir / "w"))  // the results, no temporary
    CHECK((e.path().filename() == "trace.csv" || e.path().filename() == "run.json"));
  CHECK_THAT(read_file(dir / "w" / "run.json"), Catch::Contains("\"status\": \"interrupted\""));

  const std::string watched = read_file(dir / "w" / "trace.csv");
  const auto rows = ibvs::test::parse_csv(watched);
  REQUIRE(rows.size() >= 5);
  REQUIRE(watched.back() == '\n');
  for (const auto& row : rows) CHECK(row.size() == rows[0].size());
  // Every row is the unwatched run's row: the watched trace is a prefix of it.
  const std::string full = unwatched_trace(dir, "u", sets);
  REQUIRE(full.size() > watched.size());
  CHECK(full.compare(0, watched.size(), watched) == 0);
}

TEST_CASE("Ctrl-C during --watch restores the terminal and keeps the rows written", "[watch]") {
  TempDir dir;
  Tmux tmux(dir / "tmux.sock");
  const std::string cmd = std::string("stty -a > ") + q(dir / "stty.before") + "; '" + IBVS_BINARY + "' run " +
                          kTutorial + " --watch --out " + q(dir / "w") + " --set control.tolerance=1e-9; echo $? > " +
                          q(dir / "rc.tmp") + "; stty -a > " + q(dir / "stty.after") + "; mv " + q(dir / "rc.tmp") +
                          " " + q(dir / "rc") + "; sleep 60";
  REQUIRE(tmux.start(cmd, 90, 30));
  REQUIRE(wait_for([&] { return frame_k(tmux.screen()) >= 2; }));
  tmux.keys("C-c");
  REQUIRE(wait_for([&] { return fs::exists(dir / "rc"); }));
  CHECK(read_file(dir / "rc") == "1\n");
  CHECK(read_file(dir / "stty.after") == read_file(dir / "stty.before"));
  const auto rows = ibvs::test::parse_csv(read_file(dir / "w" / "trace.csv"));
  REQUIRE(rows.size() >= 3);
  CHECK(rows.back().size() == rows[0].size());
}

TEST_CASE("a watched run to its end writes the unwatched trace byte for byte", "[watch]") {
  TempDir dir;
  const std::string sets = "--set control.max_iterations=60 --set noise.pixel_sigma=0.5";
  // Under script(1) stdout and stdin are a terminal; --speed 0 plays as fast as it can.
  const std::string inner = std::string("'") + IBVS_BINARY + "' run " + kTutorial + " --watch --speed 0 --out " +
                            q(dir / "w") + " " + sets;
  const auto r = sh("script -qfec " + q(inner) + " /dev/null </dev/null");
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("ibvs watch") && Catch::Contains("\x1b[H") && Catch::Contains("max_iterations"));
  const std::string watched = read_file(dir / "w" / "trace.csv");
  CHECK(ibvs::test::parse_csv(watched).size() == 62);  // header + iterations 0..60
  CHECK(watched == unwatched_trace(dir, "u", sets));
}

TEST_CASE("watch (--watch) without a terminal prints plain progress lines and the same trace", "[watch]") {
  TempDir dir;
  const std::string sets = "--set control.max_iterations=45";
  const auto r = run_ibvs("run " + kTutorial + " --watch --out " + q(dir / "w") + " " + sets);
  REQUIRE(r.status == 0);
  CHECK(r.out.find('\x1b') == std::string::npos);
  CHECK_THAT(r.out, Catch::Contains("error_norm"));
  // One line every 10 iterations and one for the last: k = 0, 10, ..., 40, 45.
  for (const char* k : {"\n      0 ", "\n     10 ", "\n     40 ", "\n     45 "}) CHECK_THAT(r.out, Catch::Contains(k));
  CHECK(read_file(dir / "w" / "trace.csv") == unwatched_trace(dir, "u", sets));
}
