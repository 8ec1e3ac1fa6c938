#include "summary.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <numeric>
#include <stdexcept>

#include <fmt/color.h>
#include <fmt/format.h>
#include <unistd.h>

#include "common.hpp"
#include "ibvs/io/csv.hpp"
#include "ibvs/experiment/records/summary.hpp"

namespace ibvs::app {

bool color_enabled(std::FILE* stream, bool no_color_flag) {
  if (no_color_flag) return false;
  if (const char* nc = std::getenv("NO_COLOR"); nc && *nc) return false;
  if (const char* term = std::getenv("TERM"); term && std::strcmp(term, "dumb") == 0) return false;
  return ::isatty(::fileno(stream)) == 1;
}

Tone tone_of(std::string_view status) {
  if (status == "converged") return Tone::good;
  if (status == "max_iterations" || status == "interrupted" || status == "running") return Tone::warn;
  return Tone::bad;
}

std::string SummaryText::paint(std::string_view text, Tone tone) const {
  if (!color_) return std::string(text);
  using fmt::terminal_color;
  switch (tone) {
    case Tone::plain: return std::string(text);
    case Tone::good: return fmt::format(fmt::fg(terminal_color::green) | fmt::emphasis::bold, "{}", text);
    case Tone::warn: return fmt::format(fmt::fg(terminal_color::yellow) | fmt::emphasis::bold, "{}", text);
    case Tone::bad: return fmt::format(fmt::fg(terminal_color::red) | fmt::emphasis::bold, "{}", text);
    case Tone::label: return fmt::format(fmt::emphasis::bold, "{}", text);
    case Tone::dim: return fmt::format(fmt::fg(terminal_color::bright_black), "{}", text);
    case Tone::path: return fmt::format(fmt::fg(terminal_color::cyan), "{}", text);
  }
  return std::string(text);
}

SummaryText& SummaryText::headline(std::string_view subject, std::string_view status, std::string_view detail) {
  text_ += fmt::format("{}: {}{}{}\n", paint(subject, Tone::label), paint(status, tone_of(status)),
                       detail.empty() ? "" : " ", detail);
  return *this;
}

SummaryText& SummaryText::field(std::string_view label, std::string_view value) {
  const std::string pad(label.size() < width_ ? width_ - label.size() : 1, ' ');
  text_ += fmt::format("  {}{}{}\n", paint(label, Tone::dim), pad, value);
  return *this;
}

void SummaryText::print(std::FILE* out) const {
  if (out == stdout) {
    oprint_text(text_);
    errno = 0;
    if (std::fflush(stdout) != 0) throw StdoutError(errno);
  } else if (out == stderr) {
    eprint_text(text_);
  } else {
    std::fwrite(text_.data(), 1, text_.size(), out);
    std::fflush(out);
  }
}

void LastRowSink::row(const Trial& t) {
  if (next_) next_->row(t);
  const Workspace& w = t.workspace();
  z_ = w.z, zhat_ = w.zhat, zstd_ = w.zstd;  // same sizes after the first row: no allocation
  clamped_ = w.estimator->clamped_estimates();
  estimates_ += w.n;
}

RunSummary make_run_summary(const Config& cfg, const TrialResult& r, const LastRowSink& last, double wall_seconds) {
  RunSummary s;
  s.name = cfg.name;
  s.estimator = cfg.estimator_type;
  s.features = std::string(cfg.features->family());
  s.clamped = last.clamped(), s.estimates = last.estimates();
  s.occluded = cfg.occlusion.enabled();
  s.result = r;
  s.dt = cfg.control.dt;
  s.wall_seconds = wall_seconds;
  for (Eigen::Index i = 0; i < last.z().size(); ++i) {
    s.depth_error_pct.push_back(100.0 * std::abs(last.zhat()[i] - last.z()[i]) / last.z()[i]);
    s.z.push_back(last.z()[i]);
    s.zhat.push_back(last.zhat()[i]);
  }
  return s;
}

namespace {
std::string duration(double seconds) {
  if (seconds < 1e-3) return fmt::format("{:.0f} us", seconds * 1e6);
  if (seconds < 1) return fmt::format("{:.3g} ms", seconds * 1e3);
  return fmt::format("{:.3g} s", seconds);
}
}  // namespace

std::string format_points(const std::vector<double>& pct, const std::vector<std::size_t>& which) {
  std::string text;
  for (std::size_t j = 0; j < which.size(); ++j) {
    if (j > 0 && j % 8 == 0) text += fmt::format("\n  {:{}}", "", 13);
    text += fmt::format("{}{}: {:.3g} %", j % 8 ? "  " : "", which[j], pct[which[j]]);
  }
  return text;
}

std::string format_run_summary(const RunSummary& s, bool color) {
  const TrialResult& r = s.result;
  SummaryText t(color);
  t.headline(s.name, to_string(r.status),
             fmt::format("after {} iterations ({:.4g} s simulated){}", r.iterations, r.iterations * s.dt,
                         r.reason.empty() || r.reason == to_string(r.status) ? "" : " - " + r.reason));
  if (r.rows == 0) {
    t.field("final error", "no row was written");
  } else {
    if (s.features == "points")
      t.field("final error", fmt::format("{:.4g} (normalized), {:.4g} px", r.final_error_norm, r.final_error_norm_px));
    else  // the family's error mixes units (rad, m); the pixels are the scene points' distance to their goal
      t.field("final error", fmt::format("{:.4g} (features {}), {:.4g} px (image points)", r.final_error_norm,
                                         s.features, r.final_error_norm_px));
    // Per point, wrapped eight to a line so that a grid stays readable; a large
    // cloud shows its first and its worst points only (the rest are in run.json).
    const std::size_t n = s.depth_error_pct.size();
    auto points = [&](const std::vector<std::size_t>& which) { return format_points(s.depth_error_pct, which); };
    t.field("depth error", fmt::format("mean {:.3g} %, max {:.3g} % (estimator {})", r.depth_error_pct_mean,
                                       r.depth_error_pct_max, s.estimator));
    if (s.occluded)
      t.field("occlusion", fmt::format("{} point-frames hidden, {} rows blind (fewer than 3 points seen: held still)",
                                       r.hidden_point_frames, r.blind_rows));
    if (s.clamped > 0)
      t.field("warning", fmt::format("{} of {} depth estimates sat at the estimator's clamp (min_depth, max_depth): "
                                     "its prior_depth or gains are outside its basin (docs/observer.md)",
                                     s.clamped, s.estimates > 0 ? s.estimates : s.clamped));
    std::vector<std::size_t> idx(n);
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    if (n <= kAllPoints) {
      if (n > 0) t.field("per point", points(idx));
    } else {
      // The worst first, ties by index, so the choice does not depend on the sort.
      std::vector<std::size_t> worst(kShownPoints);
      std::partial_sort_copy(idx.begin(), idx.end(), worst.begin(), worst.end(), [&](std::size_t a, std::size_t b) {
        const double ea = s.depth_error_pct[a], eb = s.depth_error_pct[b];
        const bool na = std::isnan(ea), nb = std::isnan(eb);  // NaN counts as the worst
        if (na != nb) return na;
        return ea != eb && !na ? ea > eb : a < b;
      });
      idx.resize(kShownPoints);
      t.field("per point", points(idx) + fmt::format("  ({} points in all)", n));
      t.field("worst", points(worst));
    }
  }
  t.field("time taken", fmt::format("{} wall", duration(s.wall_seconds)));
  for (const auto& [what, path] : s.files)
    t.field(what, what == "trace" ? fmt::format("{} ({} rows)", t.paint(path.string(), Tone::path), r.rows)
                                  : t.paint(path.string(), Tone::path));
  return t.str();
}

namespace {

using json = nlohmann::json;

/// A number in JSON; NaN and infinities (which JSON has not) become null.
json num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
double num_of(const json& j) { return j.is_null() ? std::nan("") : j.get<double>(); }

std::vector<double> numbers_of(const json& j) {
  std::vector<double> v;
  v.reserve(j.size());
  for (const auto& x : j) v.push_back(num_of(x));
  return v;
}

json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(num(x));
  return a;
}

Status status_of(const std::string& text) {
  for (Status st : {Status::running, Status::converged, Status::max_iterations, Status::feature_lost,
                    Status::diverged, Status::interrupted})
    if (to_string(st) == text) return st;
  throw std::runtime_error(fmt::format("status \"{}\" is none of converged, max_iterations, feature_lost, "
                                       "diverged, interrupted", text));
}

}  // namespace

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

json run_record(const Config& cfg, const RunSummary& s, const RunOrigin& origin, const std::filesystem::path& dir) {
  const TrialResult& r = s.result;
  json files = json::object();
  for (const auto& [what, path] : s.files) files[what] = path.lexically_relative(dir).string();
  json rec = {{"kind", "run"},
          {"name", s.name},
          {"status", to_string(r.status)},
          {"reason", r.reason},
          {"iterations", r.iterations},
          {"rows", r.rows},
          {"dt", s.dt},
          {"simulated_time_s", r.iterations * s.dt},
          {"final_error_norm", num(r.final_error_norm)},
          {"final_error_norm_px", num(r.final_error_norm_px)},
          {"final_true_error_norm_px", num(r.final_true_error_norm_px)},
          {"depth_error_pct_mean", num(r.depth_error_pct_mean)},
          {"depth_error_pct_max", num(r.depth_error_pct_max)},
          {"path_length_m", num(r.path_length)},
          {"points", {{"z", numbers(s.z)}, {"zhat", numbers(s.zhat)}, {"depth_error_pct", numbers(s.depth_error_pct)}}},
          {"estimator", s.estimator},
          {"features", s.features},
          {"estimates_at_clamp", s.clamped},
          {"seed", cfg.seed},
          {"trial", origin.trial >= 0 ? json(origin.trial) : json(nullptr)},
          {"config", cfg.file},
          {"config_hash", experiment::config_hash(cfg.resolved)},
          {"ibvs_version", origin.ibvs_version},
          {"command_line", origin.command_line},
          {"start_time", origin.start_time},
          {"wall_time_s", s.wall_seconds},
          {"files", files},
          {"resolved_config", cfg.resolved}};
  if (cfg.occlusion.enabled())
    rec["occlusion"] = {{"hidden_point_frames", r.hidden_point_frames}, {"blind_rows", r.blind_rows}};
  return rec;
}

RunSummary run_summary_from_record(const json& j, const std::filesystem::path& dir) {
  std::string key;
  try {
    auto at = [&](const char* k) -> const json& {
      key = k;
      return j.at(k);
    };
    RunSummary s;
    s.name = at("name").get<std::string>();
    s.estimator = at("estimator").get<std::string>();
    s.features = j.value("features", std::string("points"));
    s.clamped = j.value("estimates_at_clamp", 0LL);
    TrialResult& r = s.result;
    if (const auto o = j.find("occlusion"); o != j.end() && o->is_object()) {
      s.occluded = true;
      r.hidden_point_frames = o->value("hidden_point_frames", 0LL);
      r.blind_rows = o->value("blind_rows", 0);
    }
    r.status = status_of(at("status").get<std::string>());
    r.reason = at("reason").get<std::string>();
    r.iterations = at("iterations").get<int>();
    r.rows = at("rows").get<int>();
    r.final_error_norm = num_of(at("final_error_norm"));
    r.final_error_norm_px = num_of(at("final_error_norm_px"));
    r.final_true_error_norm_px = num_of(at("final_true_error_norm_px"));
    r.depth_error_pct_mean = num_of(at("depth_error_pct_mean"));
    r.depth_error_pct_max = num_of(at("depth_error_pct_max"));
    r.path_length = num_of(at("path_length_m"));
    s.dt = at("dt").get<double>();
    s.wall_seconds = at("wall_time_s").get<double>();
    const json& points = at("points");
    key = "points";
    s.z = numbers_of(points.at("z"));
    s.zhat = numbers_of(points.at("zhat"));
    s.depth_error_pct = numbers_of(points.at("depth_error_pct"));
    // The printed order: the trace, then the record (run.json's own order is alphabetical).
    const json& files = at("files");
    for (const char* what : {"trace", "record"})
      if (files.contains(what)) s.files.emplace_back(what, dir / files.at(what).get<std::string>());
    return s;
  } catch (const json::exception& e) {
    throw std::runtime_error(fmt::format("run.json: key \"{}\" is missing or not what ibvs writes ({})", key, e.what()));
  }
}

}  // namespace ibvs::app
