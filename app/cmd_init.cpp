// ibvs init [--preset NAME] FILE: write a starting config, plain JSON whose
// "$comment" keys explain it. The
// presets are compiled in, so an installed binary needs no data files.
#include <array>
#include <memory>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/io/atomic_file.hpp"

namespace ibvs::app {

namespace {

struct Preset {
  std::string_view name;
  std::string_view summary;
  std::string_view text;
  std::string_view next;  // the subcommand that runs it, with its flags: the hint after writing
};

// Plain JSON, so that jq, json.load and editors read it: what would be
// comments are "$comment" keys (ignored by the reader and the schema). The
// seed paper gives f = 1000 px, four points and a positioning task; the poses
// are those of the contract's example config.
constexpr std::string_view kPaper = R"json({
  "$comment": [
    "ibvs preset \"paper\": the simulation of the seed paper (depth estimation with a Gaussian particle filter for image-based visual servoing).",
    "A perspective camera with fx = fy = 1000 px, four object points and a positioning task from an initial to a desired pose; the controller uses the depths estimated by the Gaussian particle filter (\"gpf\").",
    "  ibvs run FILE --watch                      # watch it converge",
    "  ibvs estimators gpf                        # the filter's keys (particles, ...)",
    "The paper's two other cases, a coarse (10 %) and a bad (20 %) depth:",
    "  ibvs run FILE --set estimator.type=noisy --set estimator.relative_error=0.1",
    "  ibvs run FILE --set estimator.type=noisy --set estimator.relative_error=0.2",
    "Every key, with its type, default and range: ibvs keys",
    "points: object-frame points [X, Y, Z], metres: a 0.2 m square in the plane Z = 0."
  ],
  "name": "paper-gpf",
  "camera": {"$comment": "Pinhole intrinsics in pixels; no distortion.",
             "fx": 1000, "fy": 1000, "cx": 320, "cy": 240, "width": 640, "height": 480},
  "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
  "initial_pose": {"$comment": "Poses are cMo: the object frame seen from the camera (ViSP's convention).",
                   "translation": [0.1, 0.2, 2.0], "thetau_deg": [10, 20, 30]},
  "desired_pose": {"translation": [0.0, 0.0, 1.0], "thetau_deg": [0, 0, 0]},
  "control": {"$comment": "v = -gain pinv(L_hat) e, held for dt seconds; L_hat at the current features with the estimated depths. Converged when ||e|| < tolerance.",
              "gain": 0.5, "dt": 0.04, "interaction": "current",
              "max_iterations": 1000, "tolerance": 1e-5},
  "estimator": {"$comment": "The particle filter of the paper; its other keys keep their defaults.",
                "type": "gpf"},
  "noise": {"$comment": "Image noise in pixels (try 0.5); the filter is told this sigma.",
            "pixel_sigma": 0.0},
  "seed": 1
}
)json";

constexpr std::string_view kVisp = R"json({
  "$comment": [
    "ibvs preset \"visp-tutorial\": ViSP's tutorial-ibvs-4pts (four points, a 840 px camera, the object 1 m away turned by 50 degrees, the goal 0.75 m straight ahead). With the true depth this reproduces ViSP's own trace.",
    "  ibvs run FILE --watch",
    "  ibvs run FILE --set estimator.type=desired        # ViSP's \"desired depth\" variant",
    "  ibvs run FILE --set control.adaptive_gain='{\"lambda_0\": 4, \"lambda_inf\": 0.4, \"slope_0\": 30}'",
    "Every key: ibvs keys; the depth estimators: ibvs estimators",
    "points: object-frame points [X, Y, Z], metres."
  ],
  "name": "visp-tutorial-ibvs-4pts",
  "camera": {"fx": 840, "fy": 840, "cx": 320, "cy": 240, "width": 640, "height": 480},
  "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
  "initial_pose": {"$comment": "cMo, as in the tutorial: translation in metres, rotation as theta-u in degrees.",
                   "translation": [0.15, -0.1, 1.0], "thetau_deg": [10, -10, 50]},
  "desired_pose": {"translation": [0, 0, 0.75], "thetau_deg": [0, 0, 0]},
  "control": {"$comment": "The tutorial's constant gain 0.5 and its stopping rule ||e|| < 0.01.",
              "gain": 0.5, "dt": 0.04, "interaction": "current",
              "max_iterations": 2000, "tolerance": 0.01},
  "estimator": {"$comment": "\"true\": the real depth of each point (an oracle).",
                "type": "true"},
  "noise": {"pixel_sigma": 0},
  "seed": 1
}
)json";

constexpr std::string_view kMonteCarlo = R"json({
  "$comment": [
    "ibvs preset \"monte-carlo\": ViSP's tutorial task with randomized starts, a perturbed object and image noise, to measure how often a depth estimator still converges.",
    "  ibvs mc FILE --threads 2                   # DIR/trials.csv and summary.json",
    "  ibvs run FILE --trial 7 --watch            # look at one trial",
    "  ibvs mc FILE --set estimator.type=noisy --set estimator.relative_error=0.2",
    "Trial k draws only from the random stream (seed, k): results do not depend on the thread count. Every key: ibvs keys"
  ],
  "name": "visp-tutorial-monte-carlo",
  "camera": {"fx": 840, "fy": 840, "cx": 320, "cy": 240, "width": 640, "height": 480},
  "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
  "initial_pose": {"translation": [0.15, -0.1, 1.0], "thetau_deg": [10, -10, 50]},
  "desired_pose": {"translation": [0, 0, 0.75], "thetau_deg": [0, 0, 0]},
  "control": {"gain": 0.5, "dt": 0.04, "interaction": "current",
              "max_iterations": 2000, "tolerance": 0.01},
  "estimator": {"type": "noisy", "relative_error": 0.1, "mode": "random"},
  "noise": {"$comment": "Gaussian image noise on every measured pixel coordinate, px.",
            "pixel_sigma": 0.5},
  "monte_carlo": {
    "$comment": [
      "Per trial: the initial pose moved by N(0, sigma) on each axis (m) and turned by N(0, sigma) on each theta-u component (deg);",
      "each object point moved by N(0, point_sigma) on each coordinate, m;",
      "a start with a point closer than image_margin_px to the image border is redrawn."
    ],
    "trials": 200,
    "initial_translation_sigma": 0.05,
    "initial_rotation_sigma_deg": 5,
    "point_sigma": 0.01,
    "image_margin_px": 10
  },
  "seed": 1
}
)json";

constexpr std::string_view kSweep = R"json({
  "$comment": [
    "ibvs preset \"sweep\": a grid of Monte Carlo studies, the depth estimator against the image noise. Every cell runs the same trials (common random numbers), so the cells are compared on the same draws.",
    "  ibvs sweep FILE --threads 2                # DIR/sweep.csv: one row per cell",
    "  ibvs sweep FILE --vary control.gain=0.3,0.5,0.8    # add or replace an axis",
    "Every key: ibvs keys"
  ],
  "name": "visp-tutorial-sweep",
  "camera": {"fx": 840, "fy": 840, "cx": 320, "cy": 240, "width": 640, "height": 480},
  "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
  "initial_pose": {"translation": [0.15, -0.1, 1.0], "thetau_deg": [10, -10, 50]},
  "desired_pose": {"translation": [0, 0, 0.75], "thetau_deg": [0, 0, 0]},
  "control": {"gain": 0.5, "dt": 0.04, "interaction": "current",
              "max_iterations": 2000, "tolerance": 0.01},
  "estimator": {"type": "true"},
  "noise": {"pixel_sigma": 0},
  "monte_carlo": {"trials": 50, "initial_translation_sigma": 0.05, "initial_rotation_sigma_deg": 5},
  "sweep": {
    "$comment": "The axes of the grid, first one slowest: each value replaces the key's.",
    "vary": [
      {"key": "estimator", "values": [{"type": "true"},
                                      {"type": "noisy", "relative_error": 0.1},
                                      {"type": "noisy", "relative_error": 0.2}]},
      {"key": "noise.pixel_sigma", "values": [0, 0.5, 1]}
    ]
  },
  "seed": 1
}
)json";

constexpr std::array<Preset, 4> kPresets = {{
    {"visp-tutorial", "ViSP's tutorial-ibvs-4pts with the true depth (the default)", kVisp, "run {} --watch"},
    {"paper", "the seed paper's scenario: f = 1000 px, the Gaussian particle filter (gpf)", kPaper, "run {} --watch"},
    {"monte-carlo", "ViSP's task with random starts, object and image noise: for ibvs mc", kMonteCarlo,
     "mc {} --threads 2"},
    {"sweep", "estimator x image noise, a Monte Carlo study per cell: for ibvs sweep", kSweep, "sweep {}"},
}};

struct InitOptions {
  std::string file;
  std::string preset = "visp-tutorial";
  bool force = false;
  bool list = false;
};

int run_init(const InitOptions& o) {
  if (o.list) {
    for (const Preset& p : kPresets) oprint("{:<14} {}\n", p.name, p.summary);
    return kOk;
  }
  const Preset* preset = nullptr;
  std::vector<std::string> names;
  for (const Preset& p : kPresets) {
    names.emplace_back(p.name);
    if (p.name == o.preset) preset = &p;
  }
  if (!preset) {
    const std::string near = config::nearest(o.preset, names);
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    eprint("ibvs init: unknown preset \"{}\"{}; expected one of {}\n", o.preset,
           near.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", near), known);
    return kBadInput;
  }
  if (o.file.empty()) {
    eprint("ibvs init: expected the FILE to write (or --list, or - for stdout)\n");
    return kBadInput;
  }
  if (o.file == "-") {
    oprint_text(preset->text);
    return kOk;
  }
  io::AtomicFile out(o.file, o.force);
  out.write(preset->text);
  out.commit();
  oprint("wrote {} (preset {})\nnext:  ibvs validate {}  &&  ibvs {}\n", o.file, preset->name, o.file,
         fmt::format(fmt::runtime(preset->next), o.file));
  return kOk;
}

}  // namespace

void setup_init(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<InitOptions>();
  CLI::App* sub = app.add_subcommand("init", "Write a starting config (plain JSON, explained by \"$comment\" keys) from a shipped preset");
  sub->add_option("file", o->file, "Config file to write (- writes to stdout)");
  sub->add_option("-p,--preset", o->preset, "Preset: visp-tutorial (default), paper, monte-carlo, sweep");
  sub->add_flag("-f,--force", o->force, "Overwrite FILE if it exists");
  sub->add_flag("-l,--list", o->list, "List the presets and exit");
  sub->footer(
      "Examples:\n"
      "  ibvs init my.json                          # ViSP's tutorial task\n"
      "  ibvs init --preset paper paper.json        # the seed paper's scenario (gpf)\n"
      "  ibvs init --preset monte-carlo mc.json && ibvs mc mc.json\n"
      "  ibvs init --list\n"
      "The file is plain JSON (jq and json.load read it) and validates as written; its \"$comment\" keys\n"
      "explain each block (ignored by ibvs and by share/schema/config.schema.json).\n"
      "Exit status: 0 written, 2 unknown preset or FILE exists (use --force).");
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_init(*o); }); });
}

}  // namespace ibvs::app
