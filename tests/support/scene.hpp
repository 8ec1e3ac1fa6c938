#pragma once
// Test support: a small four-point scene (one point off the plane) and a sink
// that keeps each row's twist, pose, pixels and the features the controller used.
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"

namespace ibvs::test {

inline nlohmann::json four_point_scene() {
  return nlohmann::json::parse(R"({
    "camera": {"fx": 800, "fy": 800, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": [[-0.1, -0.1, 0], [0.12, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.08, 0.02]],
    "initial_pose": {"translation": [0.05, -0.04, 1.3], "thetau_deg": [8, -6, 25]},
    "desired_pose": {"translation": [0, 0, 0.9], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 0.6, "max_iterations": 800}
  })");
}

struct States final : TraceSink {
  std::vector<Twist> v;
  std::vector<SE3> pose;
  std::vector<VecX> uv, s;
  void row(const Trial& t) override {
    v.push_back(t.velocity());
    pose.push_back(t.cMo());
    uv.push_back(t.workspace().uv);
    s.push_back(t.workspace().s);
  }
};

/// Runs the nominal trial of c and keeps its rows (and its result in *r).
inline States run_states(const Config& c, TrialResult* r = nullptr) {
  States st;
  Workspace ws(c);
  const TrialSetup setup = TrialSetup::nominal(c);
  const TrialResult res = run_trial(c, ws, setup, &st);
  if (r) *r = res;
  return st;
}

}  // namespace ibvs::test
