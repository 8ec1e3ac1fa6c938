#pragma once
// What `ibvs run --watch` shows of a trial: the rows it remembers (History,
// which also forwards each row to the trace) and one frame drawn from them
// (the image plane with each point's track, the error strip, velocities and
// depths), as text for the terminal.
#include <array>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"
#include "watch_canvas.hpp"

namespace ibvs::app::watch {

/// Forwards each row to the trace and keeps what the view draws: the last
/// row, the error history and each point's track (halved when long, so memory stays bounded).
class History final : public TraceSink {
 public:
  static constexpr std::size_t kMax = 20000;

  History(TraceSink& next, Eigen::Index n) : next_(next), tracks_(static_cast<std::size_t>(n)) {}

  void row(const Trial& t) override {
    next_.row(t);
    const Workspace& w = t.workspace();
    k = t.k(), time = t.time(), e = t.error_norm(), e_px = t.error_norm_px();
    v = t.velocity();
    uv = w.uv, z = w.z, zhat = w.zhat, zstd = w.zstd;
    e_max = std::max(e_max, e);
    v_max = std::max(v_max, v.head<3>().cwiseAbs().maxCoeff());
    w_max = std::max(w_max, v.tail<3>().cwiseAbs().maxCoeff());
    ++rows;
    if (seen_++ % stride_ != 0) return;
    err.push_back(e);
    for (std::size_t i = 0; i < tracks_.size(); ++i) tracks_[i].push_back(uv.segment<2>(2 * static_cast<Eigen::Index>(i)));
    if (err.size() >= kMax) halve();
  }

  const std::vector<Vec2>& track(std::size_t i) const { return tracks_[i]; }

  int k = 0, rows = 0;
  double time = 0, e = 0, e_px = 0, e_max = 0, v_max = 0, w_max = 0;
  Twist v = Twist::Zero();
  VecX uv, z, zhat, zstd;
  std::vector<double> err;

 private:
  template <class T>
  static void keep_even(std::vector<T>& x) {
    std::size_t j = 0;
    for (std::size_t i = 0; i < x.size(); i += 2) x[j++] = x[i];
    x.resize(j);
  }
  void halve() {
    keep_even(err);
    for (auto& t : tracks_) keep_even(t);
    stride_ *= 2;
  }

  TraceSink& next_;
  std::vector<std::vector<Vec2>> tracks_;
  std::size_t seen_ = 0, stride_ = 1;
};

/// The playback speeds, in multiples of real time (0: as fast as possible).
inline constexpr std::array<double, 12> kSpeeds = {0.0625, 0.125, 0.25, 0.5, 1, 2, 4, 8, 16, 32, 64, 0};

struct ViewState {
  bool paused = false;
  double speed = 1;
};

/// "x2 (50 it/s)", or "max speed".
std::string speed_text(double mult, double dt);
/// One frame for a terminal of size (columns, rows), as ANSI text.
std::string draw(const Config& cfg, const History& h, Status status, const ViewState& vs, const Glyphs& g, bool color,
                 std::pair<int, int> size);

}  // namespace ibvs::app::watch
