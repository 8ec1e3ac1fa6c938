// ibvs plot DIR...: the figures of result folders (run, mc, sweep or a batch of
// them, or several compared), drawn by share/plot/ibvs_plot.py with matplotlib. This file only finds
// python3 and the script and hands over; what is drawn is the script's (docs/plotting.md).
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"

extern char** environ;

namespace ibvs::app {

namespace {

namespace fs = std::filesystem;

struct PlotOptions {
  std::vector<std::string> dirs;
  std::string format;  // default: the script's (png; pdf with --style paper)
  std::string out;     // default: DIR/figures (the script's default)
  std::string x;       // sweep axis on the x axis (default: the script picks)
  std::string style = "default";
  std::string size;  // WxH inches, checked by the script
  int title = 0;     // > 0 --title, < 0 --no-title, 0 the style's choice
};

bool is_executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

/// $IBVS_PYTHON, else Debian's /usr/bin/python3 (where python3-matplotlib
/// installs), else the first python3 on PATH; empty when there is none.
fs::path find_python() {
  if (const char* env = std::getenv("IBVS_PYTHON"); env && *env) return env;
  if (is_executable("/usr/bin/python3")) return "/usr/bin/python3";
  const char* path = std::getenv("PATH");
  std::string_view rest = path ? path : "";
  while (!rest.empty()) {
    const auto colon = rest.find(':');
    const std::string_view entry = rest.substr(0, colon);
    if (!entry.empty() && is_executable(fs::path(entry) / "python3")) return fs::path(entry) / "python3";
    rest = colon == std::string_view::npos ? std::string_view() : rest.substr(colon + 1);
  }
  return {};
}

/// The script in the source tree this binary was built from (a build tree),
/// else where `cmake --install` puts share/: PREFIX/share/ibvs/plot beside PREFIX/bin.
std::vector<fs::path> script_candidates() {
  std::vector<fs::path> c;
#ifdef IBVS_SOURCE_SHARE_DIR
  c.emplace_back(fs::path(IBVS_SOURCE_SHARE_DIR) / "plot" / "ibvs_plot.py");
#endif
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) c.push_back(exe.parent_path().parent_path() / "share" / "ibvs" / "plot" / "ibvs_plot.py");
  return c;
}

int run_plot(const PlotOptions& o) {
  const fs::path python = find_python();
  if (python.empty()) {
    eprint("ibvs plot: no python3 found (looked for $IBVS_PYTHON, /usr/bin/python3 and python3 on PATH); "
           "install Debian's python3-matplotlib (apt install python3-matplotlib)\n");
    return kBadInput;
  }
  fs::path script;
  std::string looked;
  for (const fs::path& p : script_candidates()) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      script = p;
      break;
    }
    looked += (looked.empty() ? "" : ", ") + p.string();
  }
  if (script.empty()) {
    eprint("ibvs plot: the plotting script ibvs_plot.py was not found (looked in {})\n",
               looked.empty() ? "no place" : looked);
    return kBadInput;
  }

  std::vector<std::string> args = {python.string(), script.string(), "--style", o.style};
  if (!o.format.empty()) args.insert(args.end(), {"--format", o.format});
  if (!o.out.empty()) args.insert(args.end(), {"--out", o.out});
  if (!o.x.empty()) args.insert(args.end(), {"--x", o.x});
  if (!o.size.empty()) args.insert(args.end(), {"--size", o.size});
  if (o.title != 0) args.emplace_back(o.title > 0 ? "--title" : "--no-title");
  args.emplace_back("--");  // a folder named "-x" stays a folder
  args.insert(args.end(), o.dirs.begin(), o.dirs.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  std::fflush(stdout);  // nothing of ours may follow the script's own lines
  pid_t pid = 0;
  if (const int err = ::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ); err != 0) {
    eprint("ibvs plot: cannot start {}: {}; install Debian's python3-matplotlib\n", python.string(),
               std::strerror(err));
    return kBadInput;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) {
      eprint("ibvs plot: waiting for {} failed: {}\n", python.string(), std::strerror(errno));
      return kFailure;
    }
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    if (code == kOk || code == kFailure || code == kBadInput) return code;  // the script's own (docs/plotting.md)
    // Not a status the script gives (an interpreter that failed at exit, ...): it did not finish as asked.
    eprint("ibvs plot: {} ended with exit status {} (expected 0, 1 or 2)\n", script.string(), code);
    return kFailure;
  }
  eprint("ibvs plot: {} was killed by signal {}\n", script.string(), WTERMSIG(status));
  return kFailure;
}

}  // namespace

void setup_plot(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* sub = app.add_subcommand("plot", "Draw the figures of result folders (run, mc, sweep, batch) with matplotlib, "
                                             "or compare several");
  sub->add_option("dir", o->dirs, "Result folders of ibvs run, mc, sweep or batch (several: compared)")->required();
  sub->add_option("--format", o->format, "Figure file format (default: png; pdf with --style paper)")
      ->check(CLI::IsMember({"png", "pdf", "svg"}));
  sub->add_option("-o,--out", o->out,
                  "Folder of the figures (default: DIR/figures; with several DIRs, figures/ in their nearest "
                  "common parent folder)");
  sub->add_option("--x", o->x, "Sweep axis on the x axis (default: the first numeric axis, the first categorical "
                               "one for the comparisons)");
  sub->add_option("--style", o->style, "paper: one-column sizes (3.5 in wide) and fonts, no titles, PDF")
      ->check(CLI::IsMember({"default", "paper"}))
      ->capture_default_str();
  sub->add_option("--size", o->size, "Every figure WIDTHxHEIGHT inches, e.g. 3.5x2.4");
  CLI::Option* title = sub->add_flag_callback("--title", [o] { o->title = 1; },
                                              "Figure titles (the default, but with --style paper)");
  title->excludes(sub->add_flag_callback("--no-title", [o] { o->title = -1; }, "No figure titles"));
  sub->footer(
      "Draws what fits the folder: for a run (trace.csv) the image-plane trajectories, the feature\n"
      "error, the velocities, the camera path in 3D, the depths with their +-2 sigma band, the condition\n"
      "number of L_hat and the estimator's extra columns (NIS with its chi-square band, ESS / M); for mc\n"
      "(trials.csv) the outcomes, the success rate with its Wilson interval and histograms of iterations\n"
      "and depth error; for a sweep (sweep.csv) lines against a numeric axis (log where the values span\n"
      "decades) and, over a categorical axis such as estimator, box plots of final depth error and\n"
      "iterations per category with the success rates as points with their intervals; with the\n"
      "traces of mc/sweep --traces, the median and 10-90 % band of depth and feature error against\n"
      "iteration. A batch folder: each member into FIGDIR/<member>/, then its runs overlaid and its\n"
      "studies compared. Several DIRs: runs overlaid (one curve per folder), studies compared (one\n"
      "category per folder). Prints the files it wrote. Needs python3 and Debian's python3-matplotlib\n"
      "(IBVS_PYTHON picks another interpreter). docs/plotting.md.\n"
      "Examples:\n"
      "  ibvs plot results/visp-tutorial/run\n"
      "  ibvs plot results/estimator-sweep/sweep --style paper --out paper/figures\n"
      "  ibvs plot results/gpf/mc results/ekf/mc --out figures/gpf-vs-ekf\n"
      "Exit status: 0 done; 1 a figure failed; 2 nothing was drawn (not a result folder, bad command line,\n"
      "python3 or matplotlib missing).");
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_plot(*o); }); });
}

}  // namespace ibvs::app
