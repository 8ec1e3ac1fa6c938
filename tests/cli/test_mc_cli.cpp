// ibvs mc / sweep / batch / run --trial, driving the real binary.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <thread>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include "support/cli.hpp"
#include "support/process.hpp"
#include "support/small_mc.hpp"

using namespace ibvs::test;
using nlohmann::json;

namespace {

using Table = std::vector<std::vector<std::string>>;

std::size_t column(const Table& t, const std::string& name) {
  const auto it = std::find(t[0].begin(), t[0].end(), name);
  REQUIRE(it != t[0].end());
  return static_cast<std::size_t>(it - t[0].begin());
}

/// numpy-style linear quantile, written here independently of the library.
double quantile_of(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1) * p;
  const double lo = v[static_cast<std::size_t>(h)];
  const double hi = v[std::min(v.size() - 1, static_cast<std::size_t>(h) + 1)];
  return lo + (h - std::floor(h)) * (hi - lo);
}

/// CSV with quoted fields (sweep values may be JSON text with commas).
Table parse_quoted_csv(const std::string& text) {
  Table t;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') cell += '"', ++i;
      else if (c == '"') quoted = false;
      else cell += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(cell), cell.clear();
    } else if (c == '\n') {
      row.push_back(cell), cell.clear();
      t.push_back(row), row.clear();
    } else {
      cell += c;
    }
  }
  return t;
}

/// Every line ends with '\n' and has the header's number of fields.
void require_whole_rows(const std::string& text) {
  REQUIRE(!text.empty());
  REQUIRE(text.back() == '\n');
  const Table t = parse_csv(text);
  for (const auto& row : t) REQUIRE(row.size() == t[0].size());
}

}  // namespace

TEST_CASE("mc: trials.csv is byte-identical for 1 and 2 threads", "[mc]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto r1 = run_ibvs("mc " + q(cfg) + " --threads 1 -q --out " + q(d / "t1"));
  const auto r2 = run_ibvs("mc " + q(cfg) + " --threads 2 -q --out " + q(d / "t2"));
  REQUIRE(r1.status == 0);
  REQUIRE(r2.status == 0);
  const std::string a = read_file(d / "t1/trials.csv"), b = read_file(d / "t2/trials.csv");
  CHECK(a == b);
  const Table t = parse_csv(a);
  REQUIRE(t.size() == 25);
  CHECK(t[0][0] == "trial");
  CHECK(t[0][7] == "depth_error_pct_max");  // the spec's eight columns first
  for (std::size_t k = 1; k < t.size(); ++k) CHECK(t[k][0] == std::to_string(k - 1));
  const json s1 = json::parse(read_file(d / "t1/summary.json")), s2 = json::parse(read_file(d / "t2/summary.json"));
  CHECK(s1["config_hash"] == s2["config_hash"]);
  CHECK(s1["threads"] == 1);
  CHECK(s2["threads"] == 2);
  CHECK(s1["partial"] == false);

  // A different --set is a different config, with another hash.
  REQUIRE(run_ibvs("mc " + q(cfg) + " -q --trials 2 --set control.gain=0.7 --out " + q(d / "t3")).status == 0);
  CHECK(json::parse(read_file(d / "t3/summary.json"))["config_hash"] != s1["config_hash"]);
}

TEST_CASE("mc: a trial equals `ibvs run --trial K`", "[mc]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " -q --out " + q(d / "mc")).status == 0);
  const Table trials = parse_csv(read_file(d / "mc/trials.csv"));
  for (int k : {0, 5, 17}) {
    const auto dir = d / ("run" + std::to_string(k));
    const auto r = run_ibvs("run " + q(cfg) + " --trial " + std::to_string(k) + " -q --out " + q(dir));
    REQUIRE(r.status == 0);
    const Table trace = parse_csv(read_file(dir / "trace.csv"));
    const auto& last = trace.back();
    const auto& row = trials[static_cast<std::size_t>(k) + 1];
    CHECK(row[column(trials, "iterations")] == last[column(trace, "iteration")]);
    CHECK(row[column(trials, "final_error_norm")] == last[column(trace, "error_norm")]);
    CHECK(row[column(trials, "final_error_norm_px")] == last[column(trace, "error_norm_px")]);
    CHECK(row[column(trials, "initial_error_norm_px")] == trace[1][column(trace, "error_norm_px")]);
    // Depth errors recomputed from the trace's per-point columns.
    double sum = 0, mx = 0;
    for (int i = 0; i < 4; ++i) {
      const double z = std::stod(last[column(trace, "z_" + std::to_string(i))]);
      const double zh = std::stod(last[column(trace, "zhat_" + std::to_string(i))]);
      sum += 100 * std::abs(zh - z) / z;
      mx = std::max(mx, 100 * std::abs(zh - z) / z);
    }
    CHECK(std::stod(row[column(trials, "depth_error_pct_mean")]) == Approx(sum / 4).epsilon(1e-12));
    CHECK(std::stod(row[column(trials, "depth_error_pct_max")]) == Approx(mx).epsilon(1e-12));
  }
}

TEST_CASE("mc: summary.json statistics agree with values computed from trials.csv", "[mc]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " -q --trials 40 --set control.max_iterations=60 --out " + q(d / "mc")).status == 0);
  const Table t = parse_csv(read_file(d / "mc/trials.csv"));
  const json s = json::parse(read_file(d / "mc/summary.json"));
  const std::size_t st = column(t, "status"), it = column(t, "iterations"), de = column(t, "depth_error_pct_mean"),
                    rd = column(t, "redraws");
  std::map<std::string, int> counts;
  std::vector<double> iters, depth;
  long redraws = 0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    ++counts[t[k][st]];
    if (t[k][st] == "converged") iters.push_back(std::stod(t[k][it]));
    if (!t[k][de].empty()) depth.push_back(std::stod(t[k][de]));
    redraws += std::stol(t[k][rd]);
  }
  REQUIRE(t.size() == 41);
  REQUIRE(counts["converged"] > 0);
  REQUIRE(counts["max_iterations"] > 0);  // both outcomes present, so the rate is not trivial
  CHECK(s["trials_done"] == 40);
  for (const auto& [name, n] : counts) CHECK(s["status_counts"][name] == n);
  const double p = counts["converged"] / 40.0;
  CHECK(s["success_rate"].get<double>() == Approx(p));
  // Wilson score interval, 95 %.
  const double z = 1.959963984540054, n = 40;
  const double c = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double h = z / (1 + z * z / n) * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n));
  CHECK(s["success_rate_ci95"][0].get<double>() == Approx(c - h));
  CHECK(s["success_rate_ci95"][1].get<double>() == Approx(c + h));
  CHECK(s["iterations_to_converge"]["median"].get<double>() == Approx(quantile_of(iters, 0.5)));
  CHECK(s["iterations_to_converge"]["p90"].get<double>() == Approx(quantile_of(iters, 0.9)));
  CHECK(s["final_depth_error_pct"]["median"].get<double>() == Approx(quantile_of(depth, 0.5)));
  CHECK(s["final_depth_error_pct"]["p90"].get<double>() == Approx(quantile_of(depth, 0.9)));
  CHECK(s["redraws"] == redraws);
}

TEST_CASE("mc: a progress line on a terminal only, and none with --quiet", "[mc]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const std::string clear_line = "\r\x1b[K";
  const auto tty = on_terminal("mc " + q(cfg) + " --threads 1 --out " + q(d / "tty"));
  INFO(tty.out);
  REQUIRE(tty.status == 0);
  // The first row always draws the line; finish() clears it before the table.
  CHECK_THAT(tty.out, Catch::Contains(clear_line + "1/24 trials") && Catch::Contains("ETA"));
  CHECK_THAT(tty.out, Catch::Contains("success rate"));
  const auto quiet = on_terminal("mc " + q(cfg) + " --threads 1 -q --out " + q(d / "quiet"));
  CHECK(quiet.status == 0);
  CHECK(quiet.out.find("ETA") == std::string::npos);
  CHECK(quiet.out.find("success rate") == std::string::npos);
  const auto piped = run_ibvs("mc " + q(cfg) + " --threads 1 --out " + q(d / "piped"));
  CHECK(piped.status == 0);
  CHECK(piped.out.find("ETA") == std::string::npos);
  CHECK(piped.out.find('\r') == std::string::npos);
  CHECK_THAT(piped.out, Catch::Contains("success rate"));
  // The files do not depend on where the output went.
  CHECK(read_file(d / "tty/trials.csv") == read_file(d / "piped/trials.csv"));
}

TEST_CASE("mc: existing results are kept without --force, and bad input exits 2", "[mc]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " -q --trials 3 --out " + q(d / "o")).status == 0);
  const std::string before = read_file(d / "o/trials.csv");
  const auto again = run_ibvs("mc " + q(cfg) + " -q --trials 5 --out " + q(d / "o"));
  CHECK(again.status == 2);
  // A study's rows are never one --force away in a message: it names a free folder instead.
  CHECK_THAT(again.out, Catch::Contains("holds the results of an earlier run") &&
                            Catch::Contains("--out " + (d / "o-2").string()) && !Catch::Contains("--force"));
  CHECK(read_file(d / "o/trials.csv") == before);
  CHECK(run_ibvs("mc " + q(cfg) + " -q --trials 5 --force --out " + q(d / "o")).status == 0);
  CHECK(parse_csv(read_file(d / "o/trials.csv")).size() == 6);

  const auto bad = run_ibvs("mc " + q(cfg) + " -q --set monte_carlo.point_sgima=1 --out " + q(d / "b"));
  CHECK(bad.status == 2);
  CHECK_THAT(bad.out, Catch::Contains("/monte_carlo/point_sgima: unknown key (did you mean \"point_sigma\"?)"));
  CHECK_FALSE(std::filesystem::exists(d / "b/trials.csv"));
}

TEST_CASE("mc: warns when its trials cannot differ and only then", "[mc]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const std::string still = " --set monte_carlo.initial_translation_sigma=0 --set monte_carlo.initial_rotation_sigma_deg=0"
                            " --set monte_carlo.point_sigma=0 --set noise.pixel_sigma=0";
  // Each source of difference alone silences it: the start spread, the noise, a random estimator.
  for (const std::string& keep : {std::string(" --set monte_carlo.point_sigma=0.003"), std::string(" --set noise.pixel_sigma=0.5"),
                                  std::string("")}) {
    INFO(keep);
    const auto r = run_ibvs("mc " + q(cfg) + " -q --trials 2 --force --out " + q(d / "a") + still + keep);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, !Catch::Contains("cannot differ"));  // the estimator draws random depths
  }
  const auto same = run_ibvs("mc " + q(cfg) + " -q --trials 3 --out " + q(d / "b") + still +
                             " --set 'estimator={\"type\": \"noisy\", \"relative_error\": 0.3}'");
  CHECK(same.status == 0);  // a warning, not an error: the run is still made
  CHECK_THAT(same.out, Catch::Contains("warning: the 3 trials of") && Catch::Contains("cannot differ") &&
                           Catch::Contains("estimator \"noisy\" draws no random numbers"));
  // And it is right: the rows are equal but for the trial index.
  const Table t = parse_csv(read_file(d / "b/trials.csv"));
  REQUIRE(t.size() == 4);
  for (std::size_t r = 2; r < 4; ++r)
    CHECK(std::vector<std::string>(t[r].begin() + 1, t[r].end()) == std::vector<std::string>(t[1].begin() + 1, t[1].end()));
}

TEST_CASE("mc: --traces writes one trace per trial, and an impossible start is an error row", "[mc]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " -q --trials 3 --traces --out " + q(d / "o")).status == 0);
  const Table t = parse_csv(read_file(d / "o/trials.csv"));
  for (int k = 0; k < 3; ++k) {
    const auto trace = d / "o/traces" / ("trial_0000" + std::to_string(k) + ".csv");
    REQUIRE(std::filesystem::exists(trace));
    CHECK(parse_csv(read_file(trace)).size() == std::stoul(t[static_cast<std::size_t>(k) + 1][3]) + 2);
  }
  const auto r = run_ibvs("mc " + q(cfg) + " -q --trials 2 --set monte_carlo.image_margin_px=300 "
                          "--set monte_carlo.max_redraws=4 --out " + q(d / "e"));
  CHECK(r.status == 1);  // every trial failed: the run did not do what was asked
  CHECK_THAT(r.out, Catch::Contains("every one of the 2 trials failed"));
  const Table e = parse_csv(read_file(d / "e/trials.csv"));
  CHECK(e[1][2] == "error");
  CHECK(e[1][column(e, "redraws")] == "4");
  CHECK_THAT(e[1][column(e, "reason")], Catch::Contains("no possible start in 5 draws"));
}

namespace {



bool temp_trials_has_rows(const std::filesystem::path& dir) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind("trials.csv.tmp.", 0) == 0 && e.path().extension() != ".journal" && e.file_size(ec) > 4000) return true;
  return false;
}

void interrupt_run(int signals) {
  TempDir d;
  // Far more trials than can run before the signal.
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto out = d / "o";
  const pid_t pid = spawn_ibvs({"mc", cfg, "--trials", "100000000", "--threads", "2", "--traces", "--allow-large", "--out", out.string()},
                               d / "log.txt");
  // Rows are flushed about once a second; wait (bounded) for some to reach the temporary file.
  REQUIRE(wait_for([&] { return temp_trials_has_rows(out); }, std::chrono::seconds(60)));
  for (int i = 0; i < signals; ++i) {
    ::kill(pid, SIGINT);
    if (i + 1 < signals) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const int status = wait_exit(pid, std::chrono::seconds(60));
  CHECK(status == 1);
  const std::string text = read_file(out / "trials.csv");
  require_whole_rows(text);
  const Table t = parse_csv(text);
  REQUIRE(t.size() > 1);
  for (std::size_t k = 1; k < t.size(); ++k) REQUIRE(t[k][0] == std::to_string(k - 1));  // a prefix, in order
  const json s = json::parse(read_file(out / "summary.json"));
  CHECK(s["partial"] == true);
  CHECK(s["trials_done"] == t.size() - 1);
  CHECK(s["trials_requested"] == 100000000);
  // Every trace is whole too (each row is one write, the file renamed when done).
  std::size_t traces = 0;
  for (const auto& e : std::filesystem::directory_iterator(out / "traces")) {
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
    ++traces;
  }
  CHECK(traces == t.size() - 1);
  CHECK_THAT(read_file(d / "log.txt"), Catch::Contains("interrupted: ") && Catch::Contains(" of 100000000 trials finished") &&
                                           Catch::Contains("--resume"));
}

}  // namespace

TEST_CASE("mc: SIGINT lets running trials finish and leaves whole files marked partial", "[mc]") {
  interrupt_run(1);
}

TEST_CASE("mc: a second SIGINT stops at once and still leaves only whole rows", "[mc]") {
  interrupt_run(2);
}

TEST_CASE("sweep: cells on common random numbers equal mc runs of the same values", "[sweep]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto r = run_ibvs("sweep " + q(cfg) + " -q --trials 6 --vary noise.pixel_sigma=0,1 "
                          "--vary 'estimator={\"type\":\"true\"},{\"type\":\"constant\",\"depth\":0.5}' --out " + q(d / "s"));
  REQUIRE(r.status == 0);
  const Table sw = parse_quoted_csv(read_file(d / "s/sweep.csv"));
  REQUIRE(sw.size() == 5);
  CHECK(sw[0][0] == "cell");
  CHECK(sw[0][1] == "noise.pixel_sigma");
  CHECK(sw[0][2] == "estimator");
  // First axis slowest.
  CHECK(sw[1][1] == "0");
  CHECK(sw[2][1] == "0");
  CHECK(sw[3][1] == "1");
  CHECK(sw[2][column(sw, "estimator_type")] == "constant");
  CHECK(sw[2][2] == "{\"depth\":0.5,\"type\":\"constant\"}");

  // Cell 3 (pixel_sigma 1, constant depth) is an mc run with those values set.
  REQUIRE(run_ibvs("mc " + q(cfg) + " -q --trials 6 --set noise.pixel_sigma=1 "
                   "--set 'estimator={\"type\":\"constant\",\"depth\":0.5}' --out " + q(d / "m")).status == 0);
  const Table mc = parse_csv(read_file(d / "m/trials.csv"));
  const Table st = parse_csv(read_file(d / "s/trials.csv"));
  REQUIRE(st.size() == 25);
  CHECK(st[0].back() == "cell");
  std::size_t matched = 0;
  for (std::size_t k = 1; k < st.size(); ++k) {
    if (st[k].back() != "3") continue;
    std::vector<std::string> row(st[k].begin(), st[k].end() - 1);
    CHECK(row == mc[++matched]);
  }
  CHECK(matched == 6);
  // sweep.csv's counts are those of trials.csv.
  int converged = 0;
  for (std::size_t k = 1; k < st.size(); ++k) converged += st[k].back() == "3" && st[k][2] == "converged";
  CHECK(sw[4][column(sw, "converged")] == std::to_string(converged));
  const json s = json::parse(read_file(d / "s/summary.json"));
  CHECK(s["cells"].size() == 4);
  CHECK(s["cells"][3]["values"]["noise.pixel_sigma"] == 1);

  // Identical for 1 thread.
  REQUIRE(run_ibvs("sweep " + q(cfg) + " -q --trials 6 --threads 1 --vary noise.pixel_sigma=0,1 "
                   "--vary 'estimator={\"type\":\"true\"},{\"type\":\"constant\",\"depth\":0.5}' --out " + q(d / "s1")).status == 0);
  CHECK(read_file(d / "s1/trials.csv") == read_file(d / "s/trials.csv"));
  CHECK(read_file(d / "s1/sweep.csv") == read_file(d / "s/sweep.csv"));
  CHECK(parse_quoted_csv(read_file(d / "s1/sweep.csv")).size() == 5);
}

TEST_CASE("sweep: a bad cell is reported with its values, and nothing to vary is an error", "[sweep]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto r = run_ibvs("sweep " + q(cfg) + " -q --vary control.gain=0.5,-1 --out " + q(d / "s"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("/control/gain: sweep cell 1 (control.gain=-1): must be > 0"));
  CHECK(run_ibvs("sweep " + q(cfg) + " -q --out " + q(d / "s")).status == 2);
  CHECK_FALSE(std::filesystem::exists(d / "s/sweep.csv"));
}

TEST_CASE("batch: a failing config does not stop the others", "[batch]") {
  TempDir d;
  std::filesystem::create_directories(d / "in");
  d.write("in/a-mc.json", kSmallMcConfig);
  json single = json::parse(kSmallMcConfig);
  single.erase("monte_carlo");
  d.write("in/b-run.json", single.dump());
  json broken = single;
  broken["camera"]["fx"] = -3;
  d.write("in/c-bad.json", broken.dump());
  json sweep = json::parse(kSmallMcConfig);
  sweep["monte_carlo"]["trials"] = 2;
  sweep["sweep"] = {{"vary", {{{"key", "control.gain"}, {"values", {0.6, 0.9}}}}}};
  d.write("in/d-sweep.json", sweep.dump());

  const auto r = run_ibvs("batch " + q(d / "in") + " -q --set monte_carlo.trials=3 --out " + q(d / "out"));
  CHECK(r.status == 1);
  CHECK_THAT(r.out, Catch::Contains("/camera/fx: must be > 0"));
  CHECK_THAT(r.out, Catch::Contains("3 of 4 configs ok"));
  CHECK(parse_csv(read_file(d / "out/a-mc/trials.csv")).size() == 4);
  CHECK(std::filesystem::exists(d / "out/b-run/trace.csv"));
  CHECK(parse_csv(read_file(d / "out/d-sweep/sweep.csv")).size() == 3);
  CHECK_FALSE(std::filesystem::exists(d / "out/c-bad"));

  // All good: exit 0.
  const auto ok = run_ibvs("batch " + q(d / "in/a-mc.json") + " " + q(d / "in/b-run.json") + " -q --out " + q(d / "ok"));
  CHECK(ok.status == 0);
}
