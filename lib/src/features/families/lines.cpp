// features "lines": each line's image as (rho, theta), ViSP 3.5's vpFeatureLine
// (servoSimuSquareLine2DCamVelocityDisplay). A line is given by two object-frame
// points P, Q; the camera measures their images p, q and the line is drawn
// through them, so pixel noise acts on the points it is fitted from. ViSP's
// branch of (rho, theta) is the one whose normal (cos theta, sin theta) is
// q - p turned by +90 deg, kept continuous under noise by line::measure. The
// plane L needs is one through the 3-D line the estimated depths of P and Q
// give (any such plane gives the same L: features/line.hpp).
#include <cmath>

#include <fmt/format.h>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/fields.hpp"
#include "ibvs/features/line.hpp"
#include "ibvs/config/number_file.hpp"
#include "ibvs/features/registry.hpp"

namespace ibvs::features {
namespace {

/// (rho, theta) of the image line through p -> q on ViSP's branch (normal = (q - p) turned +90 deg).
Vec2 image_line(const Vec2& p, const Vec2& q) {
  const Vec2 n = Vec2(p.y() - q.y(), q.x() - p.x()).normalized();
  return {n.dot(p), std::atan2(n.y(), n.x())};
}

class Lines final : public FeatureSet {
 public:
  std::string_view family() const override { return "lines"; }
  Eigen::Index rows(Eigen::Index n) const override { return n; }  // two points, two rows a line
  std::string column(Eigen::Index j) const override { return fmt::format("{}_{}", j % 2 ? "theta" : "rho", j / 2); }
  void features(const FeatureView& v, FeatureWork*, Eigen::Ref<VecX> s) const override {
    for (Eigen::Index l = 0; 4 * l < v.s.size(); ++l) {
      const Vec2 ref = image_line(v.s_true.segment<2>(4 * l), v.s_true.segment<2>(4 * l + 2));
      s.segment<2>(2 * l) = line::measure(v.s.segment<2>(4 * l), v.s.segment<2>(4 * l + 2), ref);
    }
  }
  void interaction(const FeatureView& v, const VecX& s, FeatureWork*, Eigen::Ref<MatX6> L) const override {
    for (Eigen::Index l = 0; 2 * l < s.size(); ++l) {
      const Vec3 P = v.z[2 * l] * Vec3(v.s[4 * l], v.s[4 * l + 1], 1);
      const Vec3 Q = v.z[2 * l + 1] * Vec3(v.s[4 * l + 2], v.s[4 * l + 3], 1);
      L.middleRows<2>(2 * l) = line::interaction(s[2 * l], s[2 * l + 1], line::feature_plane(line::from_points(P, Q)));
    }
  }
  void error(const VecX& s, const VecX& s_star, Eigen::Ref<VecX> e) const override {
    for (Eigen::Index j = 0; j < s.size(); j += 2) e.segment<2>(j) = line::error(s.segment<2>(j), s_star.segment<2>(j));
  }
};

config::KeyTable keys() {
  static const std::vector<config::KeySpec> k = {
      {"lines", config::Kind::array_or_file, "",
       "The lines, each as two object-frame points [[X, Y, Z], [X, Y, Z]] in metres; their images are measured and "
       "the image line drawn through them (the order of the two points sets ViSP's sign of rho, theta). Or "
       "{\"file\": \"lines.csv\"}: a file of X1 Y1 Z1 X2 Y2 Z2 lines (commas or blanks, # comments, a header line "
       "allowed; relative to the config's folder)."},
  };
  return k;
}

/// {"file": NAME}: six numbers a line, the two points of one line.
void read_lines_file(const nlohmann::json& j, const std::string& path, const FeatureContext& ctx,
                     config::Diagnostics& d, FeatureParse& out) {
  const auto file = config::read_number_file(j, path, ctx.config_file, 6, "lines",
                                             "six finite numbers X1 Y1 Z1 X2 Y2 Z2 (metres: the line's two points)", d);
  if (!file) return;
  if (file->rows.empty()) {
    d.error(path + "/file", fmt::format("{}: expected at least 1 line, found 0", file->shown));
    return;
  }
  out.points.setZero(3, static_cast<Eigen::Index>(2 * file->rows.size()));
  for (std::size_t l = 0; l < file->rows.size(); ++l) {
    const auto& v = file->rows[l];
    const auto c = static_cast<Eigen::Index>(2 * l);
    out.points.col(c) = Vec3(v[0], v[1], v[2]);
    out.points.col(c + 1) = Vec3(v[3], v[4], v[5]);
    if (out.points.col(c) == out.points.col(c + 1))
      d.error(path + "/file", fmt::format("{}: line {} of its lines: expected two different points: they make no line",
                                          file->shown, l + 1));
  }
}

FeatureParse parse(config::ObjectReader& r, const FeatureContext& ctx) {
  FeatureParse out{std::make_shared<Lines>()};
  const nlohmann::json* j = r.raw("lines");
  if (!j) {
    r.diag().error(r.path_of("lines"), "missing required key (expected an array of lines [[X, Y, Z], [X, Y, Z]])");
    return out;
  }
  if (j->is_object() && j->contains("file")) {
    read_lines_file(*j, r.path_of("lines"), ctx, r.diag(), out);
    return out;
  }
  if (!j->is_array() || j->empty()) {
    r.diag().error(r.path_of("lines"),
                   fmt::format("expected a non-empty array of lines [[X, Y, Z], [X, Y, Z]], found {}", config::show(*j)));
    return out;
  }
  out.points.setZero(3, static_cast<Eigen::Index>(2 * j->size()));
  for (std::size_t l = 0; l < j->size(); ++l) {
    const nlohmann::json& pair = (*j)[l];
    const std::string path = fmt::format("{}/{}", r.path_of("lines"), l);
    if (!pair.is_array() || pair.size() != 2) {
      r.diag().error(path, fmt::format("expected two points [[X, Y, Z], [X, Y, Z]], found {}", config::show(pair)));
      continue;
    }
    for (std::size_t e = 0; e < 2; ++e) {
      Vec3 X;
      config::read_point(pair[e], fmt::format("{}/{}", path, e), r.diag(), X);
      out.points.col(static_cast<Eigen::Index>(2 * l + e)) = X;
    }
    if (out.points.col(2 * l) == out.points.col(2 * l + 1))
      r.diag().error(path, "expected two different points: they make no line");
  }
  return out;
}

}  // namespace

extern const FeatureInfo lines{"lines", "image lines (rho, theta), each through two object points (ViSP's vpFeatureLine)",
                               keys, true, {}, {}, 1, parse};
}  // namespace ibvs::features
