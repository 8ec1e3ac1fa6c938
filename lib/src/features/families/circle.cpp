// features "circle": a circle's image ellipse as (xc, yc, n20, n11, n02), ViSP
// 3.5's vpFeatureEllipse (servoSimuCircle2DCamVelocity): the centre of the
// ellipse and its centred moments over its area. The camera measures points
// evenly spaced on the circle (contour_points) and the ellipse is fitted to
// them (a least-squares conic, exact for exact points: features/ellipse.hpp),
// so pixel noise acts on the contour. L needs the circle's plane, fitted to
// the contour points' depths (estimated; exact for true depths).
#include <fmt/format.h>

#include "ibvs/config/fields.hpp"
#include "ibvs/features/ellipse.hpp"
#include "ibvs/features/plane.hpp"
#include "ibvs/features/registry.hpp"

namespace ibvs::features {
namespace {

struct Params {
  Vec3 center = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  double radius = 0.1;
  int contour_points = 16;
};

class Circle final : public FeatureSet {
 public:
  std::string_view family() const override { return "circle"; }
  Eigen::Index rows(Eigen::Index) const override { return 5; }
  std::string column(Eigen::Index j) const override {
    static const char* names[] = {"xc", "yc", "n20", "n11", "n02"};
    return names[j];
  }
  void features(const FeatureView& v, FeatureWork*, Eigen::Ref<VecX> s) const override {
    s = ellipse::fit(Eigen::Map<const Points2>(v.s.data(), 2, v.s.size() / 2));
  }
  void interaction(const FeatureView& v, const VecX& s, FeatureWork*, Eigen::Ref<MatX6> L) const override {
    L = ellipse::interaction(s, inverse_depth_plane(v.s, v.z));
  }
};

const config::Fields<Params>& fields() {
  using F = config::Fields<Params>;
  static const F f{
      F::vec3("center", &Params::center, "", "The circle's centre in the object frame, m."),
      F::vec3("normal", &Params::normal, "", "Its plane's normal in the object frame (any length but 0)."),
      F::number("radius", &Params::radius, "", "Its radius, m.", config::above(0)),
  };
  return f;
}

const config::Fields<Params>& outer_fields() {
  using F = config::Fields<Params>;
  static const F f{
      F::other("circle", config::Kind::object, "",
               "The circle {\"center\": [X, Y, Z] m, \"normal\": [nx, ny, nz] (any length but 0), \"radius\": r m}, "
               "in the object frame."),
      F::integer("contour_points", &Params::contour_points, "16",
                 "Points measured on the circle, evenly spaced, that the ellipse is fitted to.", config::within(5, 100000)),
  };
  return f;
}

config::KeyTable keys() { return outer_fields().table(); }

FeatureParse parse(config::ObjectReader& r, const FeatureContext&) {
  Params p;
  outer_fields().read(r, p);
  FeatureParse out{std::make_shared<Circle>()};
  const nlohmann::json* cj = r.raw("circle");
  if (!cj) {
    r.diag().error(r.path_of("circle"), "missing required key (expected {\"center\": [X, Y, Z], \"normal\": [nx, ny, nz], \"radius\": r})");
    return out;
  }
  config::ObjectReader cr(cj, r.path_of("circle"), fields().table(), r.diag());
  fields().read(cr, p);
  cr.check_unknown();
  if (!(p.normal.norm() > 0)) {
    r.diag().error(cr.path_of("normal"), "expected a non-zero normal");
    return out;
  }
  out.points.resize(3, p.contour_points);
  ellipse::sample({p.normal, p.center, p.radius}, out.points);
  return out;
}

}  // namespace

extern const FeatureInfo circle{"circle",
                                "a circle's image ellipse (xc, yc, n20, n11, n02), fitted to contour points (ViSP's "
                                "vpFeatureEllipse)",
                                keys, true, {}, {}, 1, parse};
}  // namespace ibvs::features
