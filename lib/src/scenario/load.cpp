#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "ibvs/scenario/config.hpp"
#include "ibvs/scenario/blocks.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/geometry/rotation.hpp"
#include "ibvs/config/json_text.hpp"
#include "ibvs/config/number_file.hpp"
#include "ibvs/features/registry.hpp"

namespace ibvs::config {

namespace {

constexpr double kDeg = M_PI / 180.0;

SE3 read_pose(const json* j, const std::string& path, Diagnostics& d) {
  if (!j) return {};  // missing: reported by the caller
  ObjectReader r(j, path, pose_fields().table(), d);
  const Vec3 t = r.vec3("translation");
  const char* forms[] = {"thetau_deg", "rpy_deg", "quaternion"};
  int given = 0;
  for (const char* f : forms) given += r.has(f);
  Mat3 R = Mat3::Identity();
  if (j && j->is_object() && given != 1) {
    d.error(path, given == 0 ? "missing rotation: expected exactly one of \"thetau_deg\", \"rpy_deg\", \"quaternion\""
                             : "expected exactly one of \"thetau_deg\", \"rpy_deg\", \"quaternion\", found several");
  } else if (r.has("thetau_deg")) {
    R = rotation::from_thetau(r.vec3("thetau_deg") * kDeg);
  } else if (r.has("rpy_deg")) {
    R = rotation::from_rpy(r.vec3("rpy_deg") * kDeg);
  } else if (r.has("quaternion")) {
    const Vec4 q = r.vec4("quaternion");
    if (!(q.norm() > 1e-12)) d.error(r.path_of("quaternion"), "must be non-zero (it is normalized on read)");
    else R = rotation::from_quaternion(q);
  }
  r.check_unknown();
  return {R, t};
}

/// /points as {"file": "pts.csv"}: three numbers X Y Z a line, separated by
/// commas, semicolons or blanks; '#' starts a comment; a first line that is
/// not numbers is a header. The file is relative to the config's folder.
Points3 read_points_file(const json& j, const std::string& config_file, int min_points, Diagnostics& d) {
  const auto file = read_number_file(j, "/points", config_file, 3, "points", "three finite numbers X Y Z (metres)", d);
  if (!file) return Points3(3, 0);  // unreadable (reported)
  const std::string& shown = file->shown;
  std::vector<Vec3> pts;
  for (const auto& r : file->rows) pts.emplace_back(r[0], r[1], r[2]);
  if (pts.size() < static_cast<std::size_t>(min_points))
    d.error("/points/file", fmt::format("{}: expected at least {} points, found {}", shown, min_points, pts.size()));
  Points3 P(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) P.col(static_cast<Eigen::Index>(i)) = pts[i];
  return P;
}

/// /features/type: the family (points when /features is absent); null after an error.
const FeatureInfo* read_features_type(const json* j, Diagnostics& d) {
  if (!j) return find_features("points");
  if (!j->is_object()) {
    d.error("/features", fmt::format("expected an object {{\"type\": ...}}, found {}", show(*j)));
    return nullptr;
  }
  std::vector<std::string> names;
  for (const FeatureInfo* f : all_features()) names.emplace_back(f->name);
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + ("\"" + n + "\"");
  const auto it = j->find("type");
  if (it == j->end()) {
    d.error("/features/type", fmt::format("missing required key (expected one of {})", known));
    return nullptr;
  }
  if (!it->is_string()) {
    d.error("/features/type", fmt::format("expected a string, one of {}, found {}", known, show(*it)));
    return nullptr;
  }
  const std::string name = it->get<std::string>();
  const FeatureInfo* f = find_features(name);
  if (!f) {
    const std::string near = nearest(name, names);
    d.error("/features/type", fmt::format("unknown features \"{}\"{}; expected one of {}", clip(name),
                                          near.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", near), known));
  }
  return f;
}

Points3 read_points(const json* j, int min_points, Diagnostics& d) {
  if (!j) return Points3(3, 0);  // missing: reported by the top-level reader
  if (!j->is_array()) {
    d.error("/points", fmt::format("expected an array of [X, Y, Z] points, found {}", show(*j)));
    return Points3(3, 0);
  }
  if (j->size() < static_cast<std::size_t>(min_points))
    d.error("/points", fmt::format("expected at least {} point{}, found {}", min_points, min_points > 1 ? "s" : "",
                                   j->size()));
  Points3 P(3, static_cast<Eigen::Index>(j->size()));
  for (std::size_t i = 0; i < j->size(); ++i) {
    Vec3 X;
    read_point((*j)[i], fmt::format("/points/{}", i), d, X);
    P.col(static_cast<Eigen::Index>(i)) = X;
  }
  return P;
}

/// Every point in front of the camera and inside the image at this pose.
void check_visible(const Config& c, const SE3& cMo, const std::string& path, Diagnostics& d) {
  if (!cMo.rotation().allFinite()) {
    d.error(path, "the rotation is not a finite matrix: its angle is too large for double arithmetic");
    return;
  }
  for (Eigen::Index i = 0; i < c.points.cols(); ++i) {
    const Vec3 X = cMo.act(c.points.col(i));
    const Vec2 uv = c.camera.to_pixel_distorted(X.head<2>() / X.z());
    if (!X.allFinite() || (X.z() > kMinDepth && !uv.allFinite())) {
      // Values near the largest double overflow in R X + t or in the projection:
      // say so, rather than "behind the camera (Z = nan m)".
      const Vec3 t = cMo.translation(), P = c.points.col(i);
      d.error(path, fmt::format("point {} at this pose overflows double arithmetic (X = [{:.4g}, {:.4g}, {:.4g}] m, "
                                "pixel ({:.4g}, {:.4g}), from translation [{:.4g}, {:.4g}, {:.4g}] and /points/{} = "
                                "[{:.4g}, {:.4g}, {:.4g}]): expected magnitudes a camera can see",
                                i, X.x(), X.y(), X.z(), uv.x(), uv.y(), t.x(), t.y(), t.z(), i, P.x(), P.y(), P.z()));
    } else if (!(X.z() > kMinDepth)) {
      d.error(path, fmt::format("point {} is behind the camera at this pose (Z = {:.4g} m)", i, X.z()));
    } else if (!c.camera.in_image(uv)) {
      d.error(path, fmt::format("point {} projects to ({:.1f}, {:.1f}) px, outside the {}x{} image", i,
                                uv.x(), uv.y(), c.camera.width, c.camera.height));
    } else if (path == "/initial_pose" && c.occlusion.in_region(uv)) {
      d.error(path, fmt::format("point {} projects to ({:.1f}, {:.1f}) px, inside /occlusion/region: the first "
                                "image must show every point (the estimators start from it)",
                                i, uv.x(), uv.y()));
    }
  }
}

}  // namespace

Config parse(const json& j, const std::string& file) {
  Diagnostics d;
  Config c;
  c.file = file;
  if (!j.is_object()) throw ConfigError(file, {{"", fmt::format("expected a JSON object, found {}", show(j))}});

  ObjectReader top(&j, "", top_fields().table(), d);
  top_fields().read(top, c);

  if (const json* cam = top.raw("camera")) {
    ObjectReader r(cam, "/camera", camera_fields().table(), d);
    camera_fields().read(r, c.camera);
    r.check_unknown();
  } else {
    d.error("/camera", "missing required key (expected an object)");
  }
  const FeatureInfo* features = read_features_type(top.raw("features"), d);
  const bool own_points = features && features->own_points;
  if (own_points && top.has("points"))
    d.error("/points", fmt::format("features \"{}\" brings its own points (see /features ({})): expected no /points",
                                   features->name, features->name));
  else if (!own_points && !top.has("points"))
    d.error("/points", "missing required key (expected an array of [X, Y, Z] points)");
  bool from_file = false;
  const int min_points = features ? features->min_points : 3;
  const json* pj = own_points ? nullptr : top.raw("points");  // a family's own points come with it, below
  if (pj && pj->is_object() && pj->contains("file") && !pj->contains("generator")) {
    c.points = read_points_file(*pj, file, min_points, d);
    from_file = true;
  } else if (pj && pj->is_object()) {
    c.points = experiment::read_point_generator(*pj, c.seed, c.point_generator, d);
  } else if (!own_points) {
    c.points = read_points(pj, min_points, d);
  }
  if (features) {
    ObjectReader r(top.raw("features"), "/features", features->keys(), d, {"type"});
    FeatureContext ctx;
    ctx.config_file = file;
    if (!own_points) ctx.points = &c.points;
    FeatureParse fp = features->parse(r, ctx);
    r.check_unknown();
    c.features = std::move(fp.set);
    if (own_points) c.points = std::move(fp.points);
  }
  for (const char* pose : {"initial_pose", "desired_pose"})
    if (!top.has(pose)) d.error(fmt::format("/{}", pose), "missing required key (expected an object)");
  c.cMo = read_pose(top.raw("initial_pose"), "/initial_pose", d);
  c.cdMo = read_pose(top.raw("desired_pose"), "/desired_pose", d);

  {
    json storage = json::object();
    const json* cj = top.raw("control") ? top.raw("control") : &storage;
    ObjectReader r(cj, "/control", control_fields().table(), d);
    control_fields().read(r, c);
    if (const json* a = r.raw("adaptive_gain"); a && !a->is_null()) {
      ObjectReader ar(a, "/control/adaptive_gain", adaptive_gain_fields().table(), d);
      AdaptiveGain g;
      adaptive_gain_fields().read(ar, g);
      if (g.lambda_0 < g.lambda_inf)
        d.error("/control/adaptive_gain", fmt::format("lambda_0 ({}) must be >= lambda_inf ({})", g.lambda_0, g.lambda_inf));
      ar.check_unknown();
      c.control.adaptive = g;
    }
    {
      const json* lj = r.raw("large_projection");
      ObjectReader lr(lj && !lj->is_null() ? lj : &storage, "/control/large_projection", large_projection_fields().table(), d);
      auto& lp = c.control.large_projection;
      large_projection_fields().read(lr, lp);
      if (!(lp.switch_low < lp.switch_high))
        d.error("/control/large_projection/switch_low",
                fmt::format("expected switch_low < switch_high = {}, found {}", lp.switch_high, lp.switch_low));
      lr.check_unknown();
    }
    {
      const json* aj = r.raw("active_estimation");
      ObjectReader ar(aj && !aj->is_null() ? aj : &storage, "/control/active_estimation", active_estimation_fields().table(), d);
      auto& a = c.control.active;
      active_estimation_fields().read(ar, a);
      if (a.enabled && c.control.law != ControlLaw::large_projection)
        d.error("/control/active_estimation/enabled",
                "expected control.law = \"large_projection\" with active estimation (the classic law leaves no "
                "null space with 3 or more points), found law \"classic\"");
      ar.check_unknown();
    }
    r.check_unknown();
  }

  {
    json storage = json::object();
    const json* nj = top.raw("noise") ? top.raw("noise") : &storage;
    ObjectReader r(nj, "/noise", noise_fields().table(), d);
    noise_fields().read(r, c.noise);
    if (const json* vs = r.raw("velocity_sigma")) {
      if (!vs->is_array() || vs->size() != 2 || !(*vs)[0].is_number() || !(*vs)[1].is_number() ||
          !((*vs)[0].get<double>() >= 0) || !((*vs)[1].get<double>() >= 0) ||
          !std::isfinite((*vs)[0].get<double>()) || !std::isfinite((*vs)[1].get<double>())) {
        d.error("/noise/velocity_sigma",
                fmt::format("expected [translation m/s, rotation deg/s], two numbers >= 0, found {}", show(*vs)));
      } else {
        c.noise.velocity_sigma_v = (*vs)[0].get<double>();
        c.noise.velocity_sigma_w = (*vs)[1].get<double>() * kDeg;
      }
    }
    r.check_unknown();
  }

  {
    json storage = json::parse(find_key(top_fields().table(), "estimator")->default_json);
    const json* ej = top.raw("estimator") ? top.raw("estimator") : &storage;
    std::vector<std::string> names;
    for (const EstimatorInfo* e : all_estimators()) names.emplace_back(e->name);
    const EstimatorInfo* info = nullptr;
    if (!ej->is_object()) {
      d.error("/estimator", fmt::format("expected an object, found {}", show(*ej)));
    } else if (!ej->contains("type")) {
      d.error("/estimator/type", "missing required key (expected the name of a depth estimator)");
    } else if ((*ej)["type"] == true) {
      // `--set estimator.type=true` parses as JSON true: it can only mean the estimator "true".
      c.estimator_type = "true";
      info = find_estimator(c.estimator_type);
    } else if (!(*ej)["type"].is_string()) {
      d.error("/estimator/type", fmt::format("expected a string, found {}", show((*ej)["type"])));
    } else {
      c.estimator_type = (*ej)["type"].get<std::string>();
      info = find_estimator(c.estimator_type);
      if (!info) {
        std::string known;
        for (const auto& n : names) known += (known.empty() ? "" : ", ") + ("\"" + n + "\"");
        const std::string near = nearest(c.estimator_type, names);
        d.error("/estimator/type",
                fmt::format("unknown estimator \"{}\"{}; expected one of {}", clip(c.estimator_type),
                            near.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", near), known));
      }
    }
    if (info && features && !features->only_estimator.empty() && c.estimator_type != features->only_estimator)
      d.error("/estimator/type", fmt::format("features \"{}\" takes only estimator \"{}\" ({}), found \"{}\"",
                                             features->name, features->only_estimator, features->only_reason,
                                             clip(c.estimator_type)));
    if (info) {
      ObjectReader r(ej, "/estimator", info->keys(), d, {"type"});
      c.make_estimator = info->parse(r);
      r.check_unknown();
      for (const config::KeySpec& k : info->keys()) {  // a per-point array has one value per point
        const json* v = r.raw(k.name);
        if (k.kind == config::Kind::per_point && v && v->is_array() && !v->empty() &&
            v->size() != static_cast<std::size_t>(c.points.cols()))
          d.error(r.path_of(k.name), fmt::format("expected one value per point ({} points), found {} values",
                                                 c.points.cols(), v->size()));
      }
    }
  }
  if (const json* cj = top.raw("calibration_error"); cj && !cj->is_null()) {
    ObjectReader r(cj, "/calibration_error", calibration_error_fields().table(), d);
    calibration_error_fields().read(r, c.calibration);
    r.check_unknown();
  }
  c.believed_camera = c.calibration.applied_to(c.camera);
  if (const json* hj = top.raw("hand_eye_error"); hj && !hj->is_null()) {
    c.hand_eye = read_pose(hj, "/hand_eye_error", d);
    c.hand_eye_error = true;
  }
  if (const json* oj = top.raw("occlusion"); oj && !oj->is_null()) {
    ObjectReader r(oj, "/occlusion", occlusion_fields().table(), d);
    occlusion_fields().read(r, c.occlusion);
    if (r.has("region") && !r.raw("region")->is_null()) {
      const Vec4 g = r.vec4("region");
      if (!(g[0] < g[2] && g[1] < g[3]))
        d.error("/occlusion/region", fmt::format("expected [u_min, v_min, u_max, v_max] with u_min < u_max and "
                                                 "v_min < v_max, found [{}, {}, {}, {}]", g[0], g[1], g[2], g[3]));
      c.occlusion.region = g, c.occlusion.has_region = true;
    }
    r.check_unknown();
    if (c.occlusion.enabled() && !c.features->cartesian_points())
      d.error("/occlusion", fmt::format("expected features \"points\" with occlusion (a hidden point of another "
                                        "family would leave its feature undefined), found \"{}\"",
                                        c.features->family()));
  }
  c.monte_carlo = experiment::read_monte_carlo(top.raw("monte_carlo"), d);
  {  // a drawn range starts at the fixed value: a maximum below it is a typo, not a range
    const experiment::MonteCarloParams& m = c.monte_carlo;
    const auto range = [&](const char* key, double max, double base, const char* base_key) {
      if (max > 0 && max < base)
        d.error(fmt::format("/monte_carlo/{}", key),
                fmt::format("expected at least {} = {} (the smallest value drawn), or 0 not to draw, found {}", base_key,
                            base, max));
    };
    range("measurement_delay_max", m.measurement_delay_max, c.control.measurement_delay, "control.measurement_delay");
    range("command_delay_max", m.command_delay_max, c.control.command_delay, "control.command_delay");
    range("quantization_px_max", m.quantization_px_max, c.noise.quantization_px, "noise.quantization_px");
    range("loss_probability_max", m.loss_probability_max, c.occlusion.loss_probability, "occlusion.loss_probability");
    if (m.loss_probability_max > c.occlusion.loss_probability) {
      c.occlusion.drawn = true;
      if (!c.features->cartesian_points())
        d.error("/monte_carlo/loss_probability_max",
                fmt::format("expected features \"points\" for drawn losses (as /occlusion), found \"{}\"",
                            c.features->family()));
    }
  }
  c.sweep = experiment::read_sweep(top.raw("sweep"), d);
  top.check_unknown();

  // Geometry checks only make sense once the numbers themselves are right.
  if (d.empty()) {
    check_visible(c, c.cMo, "/initial_pose", d);
    check_visible(c, c.cdMo, "/desired_pose", d);
  }
  if (!d.empty()) throw ConfigError(file, d.items());
  c.resolved = j;  // copied only once valid: a hostile file may hold millions of values
  if (from_file) {  // the points themselves: a resumed or merged run needs no file beside its manifest
    json pts = json::array();
    for (Eigen::Index i = 0; i < c.points.cols(); ++i) pts.push_back({c.points(0, i), c.points(1, i), c.points(2, i)});
    c.resolved["points"] = std::move(pts);
  }
  return c;
}

Config load(const std::string& path, std::span<const std::string> overrides) {
  json j = read_json(path);
  for (const auto& o : overrides) apply_override(j, o, path);
  return parse(j, path);
}

}  // namespace ibvs::config
