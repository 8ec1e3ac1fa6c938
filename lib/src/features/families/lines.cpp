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
      {"lines", config::Kind::array, "",
       "The lines, each as two object-frame points [[X, Y, Z], [X, Y, Z]] in metres; their images are measured and "
       "the image line drawn through them (the order of the two points sets ViSP's sign of rho, theta)."},
  };
  return k;
}

FeatureParse parse(config::ObjectReader& r, const FeatureContext&) {
  FeatureParse out{std::make_shared<Lines>()};
  const nlohmann::json* j = r.raw("lines");
  if (!j) {
    r.diag().error(r.path_of("lines"), "missing required key (expected an array of lines [[X, Y, Z], [X, Y, Z]])");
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
