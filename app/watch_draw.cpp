#include "watch_draw.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace ibvs::app::watch {

std::string speed_text(double mult, double dt) {
  if (mult == 0) return "max speed";
  return fmt::format("x{:g} ({:.3g} it/s)", mult, mult / dt);
}

std::string draw(const Config& cfg, const History& h, Status status, const ViewState& vs, const Glyphs& g, bool color,
                 std::pair<int, int> size) {
  const auto [W, H] = size;
  Canvas cv(std::max(W, 20), std::max(H - 1, 8));
  const Style dim{kGrey, false}, bold{kDefault, true};
  const int n = static_cast<int>(h.z.size());

  // Title and status lines.
  int c = cv.text(0, 0, "ibvs watch", bold);
  c = cv.text(0, c, fmt::format("{}{}{}estimator {}{}k {}{}t {:.3f} s", g.dot, cfg.name, g.dot, cfg.estimator_type,
                                g.dot, h.k, g.dot, h.time));
  cv.text(0, c, fmt::format("{}{} {:.3e} ({:.4g} px)", g.dot, g.e_norm, h.e, h.e_px));
  const std::string state = status != Status::running ? std::string(to_string(status)) : vs.paused ? "paused" : "running";
  const Color state_color = status == Status::converged                          ? kGreen
                            : status == Status::running && !vs.paused             ? kCyan
                            : status == Status::running || status == Status::max_iterations ||
                                      status == Status::interrupted ? kYellow
                                                                    : kRed;
  c = cv.text(1, 0, state, Style{state_color, true});
  c = cv.text(1, c, fmt::format("  {}", speed_text(vs.speed, cfg.control.dt)));
  cv.text(1, c + 3, status == Status::running ? "space pause  s step  +/- speed  q quit" : "", dim);

  // Panel sizes: the image gets what the side panel leaves.
  constexpr int kPanel = 46, kStrip = 4;
  const bool side = cv.cols() >= kPanel + 30;
  const int avail_w = side ? cv.cols() - kPanel - 1 : cv.cols();
  const int below = side ? 0 : 8 + std::min(n, 6) + 1;
  const int avail_h = cv.rows() - 2 - (kStrip + 1) - 2 - below;
  const double aspect = static_cast<double>(cfg.camera.height) / cfg.camera.width;
  int gw = std::max(avail_w - 2, 4);
  int gh = static_cast<int>(std::lround(gw * aspect * 0.5));  // a cell is about twice as tall as wide
  if (gh > avail_h) gh = std::max(avail_h, 3), gw = std::max(static_cast<int>(std::lround(gh * 2 / aspect)), 4);
  gw = std::min(gw, std::max(avail_w - 2, 4));

  // Image plane: tracks, desired points, current points.
  const int r0 = 2;
  draw_box(cv, r0, 0, gh + 2, gw + 2, g, fmt::format("image {}x{} px", cfg.camera.width, cfg.camera.height));
  auto cell_of = [&](const Vec2& uv, int& r, int& cc) {
    if (!uv.allFinite()) return false;
    cc = static_cast<int>(std::floor(uv.x() / cfg.camera.width * gw));
    r = static_cast<int>(std::floor(uv.y() / cfg.camera.height * gh));
    if (cc < 0 || r < 0 || cc >= gw || r >= gh) return false;
    return true;
  };
  // Desired image (the same every trial of this config: s* projected at cdMo).
  std::vector<Vec2> desired;
  for (Eigen::Index i = 0; i < cfg.points.cols(); ++i) {
    const Vec3 X = cfg.cdMo.act(cfg.points.col(i));
    desired.push_back(cfg.camera.to_pixel_distorted(X.head<2>() / X.z()));
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    const Style st{kPointColors[i % kPointColors.size()], false};
    int r, cc;
    for (const Vec2& p : h.track(i))
      if (cell_of(p, r, cc)) cv.put(r0 + 1 + r, 1 + cc, g.track, st);
  }
  for (std::size_t i = 0; i < desired.size(); ++i) {
    int r, cc;
    if (cell_of(desired[i], r, cc)) cv.put(r0 + 1 + r, 1 + cc, g.desired, Style{kPointColors[i % kPointColors.size()], true});
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    int r, cc;
    if (h.rows > 0 && cell_of(h.uv.segment<2>(2 * static_cast<Eigen::Index>(i)), r, cc))
      cv.put(r0 + 1 + r, 1 + cc, point_label(i), Style{kPointColors[i % kPointColors.size()], true});
  }
  cv.text(r0 + gh + 1, gw - 26, " 0-9 current  + desired ", dim, gw + 1);

  // Error strip (log scale): the whole history squeezed into the width.
  const int sr = r0 + gh + 2;
  const int sw = std::max(gw + 2 - 10, 4);
  const double lo = std::log10(cfg.tolerance) - 0.3;
  const double hi = std::max(std::log10(std::max(h.e_max, cfg.tolerance)) + 0.05, lo + 1);
  cv.text(sr, 0, fmt::format("{} log scale, tolerance {:g}", g.e_norm, cfg.tolerance), dim);
  cv.text(sr + 1, 0, fmt::format("{:>8.1e}", std::pow(10, hi)), dim);
  cv.text(sr + kStrip, 0, fmt::format("{:>8.1e}", std::pow(10, lo)), dim);
  for (int r = 0; r < kStrip; ++r) cv.put(sr + 1 + r, 9, g.axis, dim);
  const std::size_t N = h.err.size();
  for (int col = 0; col < sw && N > 0; ++col) {
    std::size_t idx;
    if (N <= static_cast<std::size_t>(sw)) {
      if (static_cast<std::size_t>(col) >= N) break;
      idx = static_cast<std::size_t>(col);
    } else {
      idx = static_cast<std::size_t>(col) * (N - 1) / static_cast<std::size_t>(sw - 1);
    }
    const double e = h.err[idx];
    const double f = e > 0 ? (std::log10(e) - lo) / (hi - lo) : 0;
    const int level = std::clamp(static_cast<int>(std::lround(f * 8 * kStrip)), 0, 8 * kStrip);
    const Style st{e < cfg.tolerance ? kGreen : kCyan, false};
    for (int r = 0; r < kStrip; ++r) {
      const int fill = std::clamp(level - (kStrip - 1 - r) * 8, 0, 8);
      cv.put(sr + 1 + r, 10 + col, g.level[static_cast<std::size_t>(fill)], st);
    }
  }

  // Velocities and depths: beside the image, or below the strip on a narrow terminal.
  int pr = side ? 2 : sr + kStrip + 2;
  const int pc = side ? avail_w + 1 : 0;
  cv.text(pr++, pc, "velocity (camera frame)", bold);
  constexpr std::array<const char*, 6> names = {"vx", "vy", "vz", "wx", "wy", "wz"};
  constexpr int kHalf = 8;
  for (int j = 0; j < 6; ++j, ++pr) {
    const double x = h.v[j];
    const double scale = j < 3 ? h.v_max : h.w_max;
    int cc = cv.text(pr, pc, fmt::format("{} {:+.3e} {} ", names[static_cast<std::size_t>(j)], x, j < 3 ? "m/s  " : "rad/s"));
    const int fill = scale > 0 ? static_cast<int>(std::lround(std::abs(x) / scale * kHalf)) : 0;
    cv.put(pr, cc + kHalf, g.axis, dim);
    for (int b = 1; b <= std::min(fill, kHalf); ++b)
      cv.put(pr, cc + kHalf + (x < 0 ? -b : b), g.bar, Style{j < 3 ? kBlue : kMagenta, false});
  }
  cv.text(pr++, pc, fmt::format("bars: |v| / {:.2e} m/s, |w| / {:.2e} rad/s", h.v_max, h.w_max), dim);
  ++pr;
  cv.text(pr++, pc, "depth per point (m)", bold);
  cv.text(pr++, pc, " #    true z     zhat      std   error", dim);
  const int last_row = cv.rows() - 1;
  for (int i = 0; i < n; ++i, ++pr) {
    if (pr >= last_row && i < n - 1) {
      cv.text(pr, pc, fmt::format("   ... {} more points", n - i), dim);
      break;
    }
    const std::size_t ui = static_cast<std::size_t>(i);
    const double err = 100.0 * std::abs(h.zhat[i] - h.z[i]) / h.z[i];
    cv.put(pr, pc + 1, point_label(ui), Style{kPointColors[ui % kPointColors.size()], true});
    cv.text(pr, pc + 2, fmt::format("  {:8.4f} {:8.4f} {:>8} {:6.2f}%", h.z[i], h.zhat[i],
                                    std::isfinite(h.zstd[i]) ? fmt::format("{:.4f}", h.zstd[i]) : "-", err));
  }
  return cv.render(color);
}

}  // namespace ibvs::app::watch
