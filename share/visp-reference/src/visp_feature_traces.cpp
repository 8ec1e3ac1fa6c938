// Reference traces of ViSP 3.5 visual-servoing feature families, for the ibvs
// feature layer's tests. Standalone: uses ViSP's public API only.
//
//   visp-feature-traces OUTDIR [SCENE...]
//
// SCENE is <family>-<scene> with family in {polar, lines, circle, moments,
// pbvs, 2half} and scene in {example, other}; without SCENE every scene is
// written. For each scene it writes OUTDIR/<scene>.trace.csv and
// OUTDIR/<scene>.json and prints a one-line summary on stdout.
//
// Loop, for every scene (the same as ibvs's):
//   for k = 0..max_iterations:
//     cMo_k = wMc^-1 * wMo; build the current features at cMo_k;
//     v_k = task.computeControlLaw(); write row k;
//     if ||task.getError()|| < tolerance: stop; if k == max_iterations: stop;
//     robot.setVelocity(vpRobot::CAMERA_FRAME, v_k)
// with vpSimulatorCamera, sampling time dt, velocity saturation off.

#include <visp3/core/vpCircle.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpLine.h>
#include <visp3/core/vpMath.h>
#include <visp3/core/vpMomentCommon.h>
#include <visp3/core/vpMomentObject.h>
#include <visp3/core/vpPlane.h>
#include <visp3/core/vpPoint.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeatureBuilder.h>
#include <visp3/visual_features/vpFeatureEllipse.h>
#include <visp3/visual_features/vpFeatureLine.h>
#include <visp3/visual_features/vpFeatureMomentCommon.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/visual_features/vpFeaturePoint3D.h>
#include <visp3/visual_features/vpFeaturePointPolar.h>
#include <visp3/visual_features/vpFeatureThetaU.h>
#include <visp3/visual_features/vpFeatureTranslation.h>
#include <visp3/vs/vpServo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Vec3 = std::array<double, 3>;

struct Pose {
  Vec3 t;
  Vec3 tu_deg; // theta-u, degrees; ViSP gets vpMath::rad() of each component
};

struct Circle3 {
  Vec3 center, normal;
  double radius;
};

struct Scene {
  std::string name;   // <family>-<scene>
  std::string family; // polar lines circle moments pbvs 2half
  Pose initial, desired;
  double gain = 1.0;
  double dt = 0.04;
  std::string interaction = "current";
  int max_iterations = 2000;
  double tolerance = 1e-5;
  bool l_cVe_eJe = false;                         // polar example: EYEINHAND_L_cVe_eJe
  std::vector<Vec3> points;                       // object frame
  std::vector<std::array<Vec3, 2>> lines;         // two points P, Q of each line
  std::vector<std::array<double, 8>> line_planes; // ViSP planes (A1 B1 C1 D1 A2 B2 C2 D2); empty: from P, Q
  Circle3 circle{};
  int point_index = 0; // 2half
  bool expect_converged = true;
};

vpHomogeneousMatrix toM(const Pose &p)
{
  return vpHomogeneousMatrix(p.t[0], p.t[1], p.t[2], vpMath::rad(p.tu_deg[0]), vpMath::rad(p.tu_deg[1]),
                             vpMath::rad(p.tu_deg[2]));
}

vpServo::vpServoIteractionMatrixType interactionType(const std::string &s)
{
  if (s == "current")
    return vpServo::CURRENT;
  if (s == "desired")
    return vpServo::DESIRED;
  if (s == "mean")
    return vpServo::MEAN;
  throw std::runtime_error("unknown interaction " + s);
}

// Shortest decimal that reads back as the same double (for the JSON files).
std::string num(double v)
{
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::ostringstream o;
    o << static_cast<long long>(v);
    return o.str();
  }
  for (int p = 1; p <= 17; ++p) {
    std::ostringstream o;
    o << std::setprecision(p) << v;
    if (std::stod(o.str()) == v)
      return o.str();
  }
  std::ostringstream o;
  o << std::setprecision(17) << v;
  return o.str();
}

std::string vec(const Vec3 &v) { return "[" + num(v[0]) + ", " + num(v[1]) + ", " + num(v[2]) + "]"; }

Vec3 transform(const vpHomogeneousMatrix &M, const Vec3 &X)
{
  Vec3 r;
  for (unsigned i = 0; i < 3; ++i)
    r[i] = M[i][0] * X[0] + M[i][1] * X[1] + M[i][2] * X[2] + M[i][3];
  return r;
}

Vec3 cross(const Vec3 &a, const Vec3 &b)
{
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

double dot(const Vec3 &a, const Vec3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Vec3 normalized(const Vec3 &a)
{
  double n = std::sqrt(dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

// What the scene shows the camera, for the image-size check: the object
// points (polar, moments, pbvs, 2half), the lines' two points, or 16 points
// of the circle.
std::vector<Vec3> displayPoints(const Scene &sc)
{
  std::vector<Vec3> out;
  if (sc.family == "lines") {
    for (auto &l : sc.lines) {
      out.push_back(l[0]);
      out.push_back(l[1]);
    }
  } else if (sc.family == "circle") {
    Vec3 n = normalized(sc.circle.normal);
    Vec3 a = std::fabs(n[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    Vec3 u = normalized(cross(n, a));
    Vec3 w = cross(n, u);
    for (int i = 0; i < 16; ++i) {
      double c = std::cos(2 * M_PI * i / 16), s = std::sin(2 * M_PI * i / 16);
      Vec3 X;
      for (int j = 0; j < 3; ++j)
        X[j] = sc.circle.center[j] + sc.circle.radius * (c * u[j] + s * w[j]);
      out.push_back(X);
    }
  } else {
    out = sc.points;
  }
  return out;
}

struct Result {
  int rows = 0;
  double final_error = 0;
  bool converged = false;
  double max_abs_xy = 0; // largest |x| or |y| (normalized) of the display points over the run
  double min_z = 1e300;  // smallest depth of the display points over the run
  double check = 0;      // lines: largest |rho|, |theta| difference between ViSP and the P x Q rule
  unsigned m = 0;        // task dimension
};

// The loop shared by every family. `update` rebuilds the current features at cMo.
Result runLoop(const Scene &sc, vpServo &task, vpSimulatorCamera &robot, const vpHomogeneousMatrix &cMo0,
               const std::function<void(const vpHomogeneousMatrix &)> &update, std::ostream &csv)
{
  Result r;
  vpHomogeneousMatrix wMc, wMo;
  robot.getPosition(wMc);
  wMo = wMc * cMo0;
  const std::vector<Vec3> disp = displayPoints(sc);
  csv << std::setprecision(17);
  for (int k = 0; k <= sc.max_iterations; ++k) {
    robot.getPosition(wMc);
    vpHomogeneousMatrix cMo = wMc.inverse() * wMo;
    update(cMo);
    vpColVector v = task.computeControlLaw();
    vpColVector e = task.getError();
    double en = std::sqrt(e.sumSquare());
    if (k == 0) {
      r.m = e.size();
      csv << "iteration,error_norm,vx,vy,vz,wx,wy,wz,tx,ty,tz,tux,tuy,tuz";
      for (unsigned i = 0; i < task.s.size(); ++i)
        csv << ",s_" << i;
      for (unsigned i = 0; i < e.size(); ++i)
        csv << ",e_" << i;
      csv << "\n";
    }
    vpTranslationVector t = cMo.getTranslationVector();
    vpThetaUVector tu(cMo.getRotationMatrix());
    csv << k << "," << en;
    for (unsigned i = 0; i < 6; ++i)
      csv << "," << v[i];
    for (unsigned i = 0; i < 3; ++i)
      csv << "," << t[i];
    for (unsigned i = 0; i < 3; ++i)
      csv << "," << tu[i];
    for (unsigned i = 0; i < task.s.size(); ++i)
      csv << "," << task.s[i];
    for (unsigned i = 0; i < e.size(); ++i)
      csv << "," << e[i];
    csv << "\n";
    for (auto &X : disp) {
      Vec3 c = transform(cMo, X);
      r.min_z = std::min(r.min_z, c[2]);
      r.max_abs_xy = std::max(r.max_abs_xy, std::max(std::fabs(c[0] / c[2]), std::fabs(c[1] / c[2])));
    }
    r.rows = k + 1;
    r.final_error = en;
    if (en < sc.tolerance) {
      r.converged = true;
      break;
    }
    if (k == sc.max_iterations)
      break;
    robot.setVelocity(vpRobot::CAMERA_FRAME, v);
  }
  return r;
}

void setupRobot(vpSimulatorCamera &robot, const Scene &sc)
{
  robot.setSamplingTime(sc.dt);
  robot.setMaxTranslationVelocity(1e9); // saturation off
  robot.setMaxRotationVelocity(1e9);
}

// ---------------------------------------------------------------- polar
Result runPolar(const Scene &sc, std::ostream &csv)
{
  vpHomogeneousMatrix cMo = toM(sc.initial), cMod = toM(sc.desired);
  vpServo task;
  vpSimulatorCamera robot;
  setupRobot(robot, sc);
  const size_t n = sc.points.size();
  std::vector<vpPoint> point(n);
  for (size_t i = 0; i < n; ++i)
    point[i].setWorldCoordinates(sc.points[i][0], sc.points[i][1], sc.points[i][2]);
  std::vector<vpFeaturePointPolar> pd(n), p(n);
  for (size_t i = 0; i < n; ++i) {
    point[i].track(cMod);
    vpFeatureBuilder::create(pd[i], point[i]);
  }
  for (size_t i = 0; i < n; ++i) {
    point[i].track(cMo);
    vpFeatureBuilder::create(p[i], point[i]);
  }
  vpMatrix eJe;
  if (sc.l_cVe_eJe) { // as the example: articular control with cVe = I, eJe of the simulator (= I)
    task.setServo(vpServo::EYEINHAND_L_cVe_eJe);
    vpHomogeneousMatrix cMe;
    vpVelocityTwistMatrix cVe(cMe);
    task.set_cVe(cVe);
    robot.get_eJe(eJe);
    task.set_eJe(eJe);
  } else {
    task.setServo(vpServo::EYEINHAND_CAMERA);
  }
  task.setInteractionMatrixType(interactionType(sc.interaction));
  for (size_t i = 0; i < n; ++i)
    task.addFeature(p[i], pd[i]);
  task.setLambda(sc.gain);
  return runLoop(sc, task, robot, cMo,
                 [&](const vpHomogeneousMatrix &c) {
                   if (sc.l_cVe_eJe) {
                     robot.get_eJe(eJe);
                     task.set_eJe(eJe);
                   }
                   for (size_t i = 0; i < n; ++i) {
                     point[i].track(c);
                     vpFeatureBuilder::create(p[i], point[i]);
                   }
                 },
                 csv);
}

// ---------------------------------------------------------------- lines
std::array<double, 8> planesFromPoints(const Vec3 &P, const Vec3 &Q)
{
  // Two planes through the line P-Q with N1 x N2 along Q - P (this fixes
  // ViSP's sign of (rho, theta); see the data README).
  Vec3 d = {Q[0] - P[0], Q[1] - P[1], Q[2] - P[2]};
  Vec3 ad = {std::fabs(d[0]), std::fabs(d[1]), std::fabs(d[2])};
  Vec3 axis = {0, 0, 0};
  int imin = (ad[0] <= ad[1] && ad[0] <= ad[2]) ? 0 : (ad[1] <= ad[2] ? 1 : 2);
  axis[imin] = 1;
  Vec3 N1 = normalized(cross(d, axis));
  Vec3 N2 = normalized(cross(d, N1));
  return {N1[0], N1[1], N1[2], -dot(N1, P), N2[0], N2[1], N2[2], -dot(N2, P)};
}

Result runLines(const Scene &sc, std::ostream &csv)
{
  vpHomogeneousMatrix cMo = toM(sc.initial), cMod = toM(sc.desired);
  vpServo task;
  vpSimulatorCamera robot;
  setupRobot(robot, sc);
  const size_t n = sc.lines.size();
  std::vector<vpLine> line(n);
  for (size_t i = 0; i < n; ++i) {
    std::array<double, 8> pl = sc.line_planes.empty() ? planesFromPoints(sc.lines[i][0], sc.lines[i][1])
                                                      : sc.line_planes[i];
    line[i].setWorldCoordinates(pl[0], pl[1], pl[2], pl[3], pl[4], pl[5], pl[6], pl[7]);
  }
  std::vector<vpFeatureLine> ld(n), l(n);
  for (size_t i = 0; i < n; ++i) {
    line[i].track(cMod);
    vpFeatureBuilder::create(ld[i], line[i]);
  }
  for (size_t i = 0; i < n; ++i) {
    line[i].track(cMo);
    vpFeatureBuilder::create(l[i], line[i]);
  }
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(interactionType(sc.interaction), vpServo::PSEUDO_INVERSE);
  for (size_t i = 0; i < n; ++i)
    task.addFeature(l[i], ld[i]);
  task.setLambda(sc.gain);
  double check = 0;
  auto rule = [&](const vpHomogeneousMatrix &c, size_t i, double rho, double theta) {
    // rho, theta from the two config points: n = Pc x Qc, theta = atan2(ny, nx), rho = -nz / hypot(nx, ny)
    Vec3 nn = cross(transform(c, sc.lines[i][0]), transform(c, sc.lines[i][1]));
    double th = std::atan2(nn[1], nn[0]);
    double rh = -nn[2] / std::hypot(nn[0], nn[1]);
    double dth = std::remainder(th - theta, 2 * M_PI);
    check = std::max(check, std::max(std::fabs(rh - rho), std::fabs(dth)));
  };
  for (size_t i = 0; i < n; ++i)
    rule(cMod, i, ld[i].getRho(), ld[i].getTheta());
  Result r = runLoop(sc, task, robot, cMo,
                     [&](const vpHomogeneousMatrix &c) {
                       for (size_t i = 0; i < n; ++i) {
                         line[i].track(c);
                         vpFeatureBuilder::create(l[i], line[i]);
                         rule(c, i, l[i].getRho(), l[i].getTheta());
                       }
                     },
                     csv);
  r.check = check;
  return r;
}

// ---------------------------------------------------------------- circle
Result runCircle(const Scene &sc, std::ostream &csv)
{
  vpHomogeneousMatrix cMo = toM(sc.initial), cMod = toM(sc.desired);
  vpServo task;
  vpSimulatorCamera robot;
  setupRobot(robot, sc);
  vpCircle circle;
  const Circle3 &C = sc.circle;
  circle.setWorldCoordinates(C.normal[0], C.normal[1], C.normal[2], C.center[0], C.center[1], C.center[2], C.radius);
  vpFeatureEllipse pd, p;
  circle.track(cMod);
  vpFeatureBuilder::create(pd, circle);
  circle.track(cMo);
  vpFeatureBuilder::create(p, circle);
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(interactionType(sc.interaction)); // the example leaves vpServo's default, DESIRED
  task.addFeature(p, pd);
  task.setLambda(sc.gain);
  return runLoop(sc, task, robot, cMo,
                 [&](const vpHomogeneousMatrix &c) {
                   circle.track(c);
                   vpFeatureBuilder::create(p, circle);
                 },
                 csv);
}

// ---------------------------------------------------------------- moments
void planeToABC(const vpHomogeneousMatrix &cMo, double &A, double &B, double &C)
{
  // as the example: the object plane z = 0 in the camera frame, as 1/Z = A x + B y + C
  vpPlane pl;
  pl.setABCD(0, 0, 1.0, 0);
  pl.changeFrame(cMo);
  if (std::fabs(pl.getD()) < std::numeric_limits<double>::epsilon())
    throw std::runtime_error("plane through the camera centre");
  A = -pl.getA() / pl.getD();
  B = -pl.getB() / pl.getD();
  C = -pl.getC() / pl.getD();
}

Result runMoments(const Scene &sc, std::ostream &csv)
{
  vpHomogeneousMatrix cMo = toM(sc.initial), cdMo = toM(sc.desired);
  vpServo task;
  vpSimulatorCamera robot;
  setupRobot(robot, sc);
  auto fill = [&](vpMomentObject &obj, const vpHomogeneousMatrix &c) {
    std::vector<vpPoint> pts;
    for (auto &X : sc.points) {
      vpPoint p(X[0], X[1], X[2]);
      p.track(c);
      pts.push_back(p);
    }
    obj.fromVector(pts);
  };
  vpMomentObject src(6), dst(6);
  src.setType(vpMomentObject::DISCRETE);
  fill(src, cMo);
  dst.setType(vpMomentObject::DISCRETE);
  fill(dst, cdMo);

  double A, B, C, Ad, Bd, Cd;
  planeToABC(cMo, A, B, C);
  planeToABC(cdMo, Ad, Bd, Cd);
  vpTranslationVector vec;
  cdMo.extract(vec);
  // both databases use the DESIRED object's surface, mu3 and alpha, and cdMo's tz as Z*
  vpMomentCommon moments(vpMomentCommon::getSurface(dst), vpMomentCommon::getMu3(dst), vpMomentCommon::getAlpha(dst),
                         vec[2]);
  vpMomentCommon momentsDes(vpMomentCommon::getSurface(dst), vpMomentCommon::getMu3(dst),
                            vpMomentCommon::getAlpha(dst), vec[2]);
  vpFeatureMomentCommon featureMoments(moments);
  vpFeatureMomentCommon featureMomentsDes(momentsDes);
  moments.updateAll(src);
  momentsDes.updateAll(dst);
  featureMoments.updateAll(A, B, C);
  featureMomentsDes.updateAll(Ad, Bd, Cd);

  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(interactionType(sc.interaction));
  task.addFeature(featureMoments.getFeatureGravityNormalized(), featureMomentsDes.getFeatureGravityNormalized());
  task.addFeature(featureMoments.getFeatureAn(), featureMomentsDes.getFeatureAn());
  task.addFeature(featureMoments.getFeatureCInvariant(), featureMomentsDes.getFeatureCInvariant(),
                  (1 << 3) | (1 << 5));
  task.addFeature(featureMoments.getFeatureAlpha(), featureMomentsDes.getFeatureAlpha());
  task.setLambda(sc.gain);

  vpMomentObject obj(6);
  obj.setType(vpMomentObject::DISCRETE);
  return runLoop(sc, task, robot, cMo,
                 [&](const vpHomogeneousMatrix &c) {
                   double a, b, cc;
                   planeToABC(c, a, b, cc);
                   fill(obj, c);
                   moments.updateAll(obj);
                   featureMoments.updateAll(a, b, cc);
                 },
                 csv);
}

// ---------------------------------------------------------------- pbvs
Result runPbvs(const Scene &sc, std::ostream &csv)
{
  vpHomogeneousMatrix cMo = toM(sc.initial), cdMo = toM(sc.desired);
  vpServo task;
  vpSimulatorCamera robot;
  setupRobot(robot, sc);
  vpHomogeneousMatrix cdMc = cdMo * cMo.inverse();
  vpFeatureTranslation t(vpFeatureTranslation::cdMc);
  vpFeatureThetaU tu(vpFeatureThetaU::cdRc);
  t.buildFrom(cdMc);
  tu.buildFrom(cdMc);
  vpFeatureTranslation td(vpFeatureTranslation::cdMc); // s* = 0, never built
  vpFeatureThetaU tud(vpFeatureThetaU::cdRc);          // s* = 0
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(interactionType(sc.interaction));
  task.addFeature(t, td);
  task.addFeature(tu, tud);
  task.setLambda(sc.gain);
  return runLoop(sc, task, robot, cMo,
                 [&](const vpHomogeneousMatrix &c) {
                   vpHomogeneousMatrix m = cdMo * c.inverse();
                   t.buildFrom(m);
                   tu.buildFrom(m);
                 },
                 csv);
}

// ---------------------------------------------------------------- 2half
Result run2half(const Scene &sc, std::ostream &csv)
{
  vpHomogeneousMatrix cMo = toM(sc.initial), cdMo = toM(sc.desired);
  vpServo task;
  vpSimulatorCamera robot;
  setupRobot(robot, sc);
  const Vec3 &X = sc.points[sc.point_index];
  vpPoint point(X[0], X[1], X[2]);
  point.track(cMo);
  vpPoint pointd(X[0], X[1], X[2]);
  pointd.track(cdMo);
  vpFeaturePoint p, pd;
  vpFeatureBuilder::create(p, point);
  vpFeatureBuilder::create(pd, pointd);
  vpFeaturePoint3D Z, Zd;
  vpFeatureBuilder::create(Z, point);
  vpFeatureBuilder::create(Zd, pointd);
  vpHomogeneousMatrix cdMc = cdMo * cMo.inverse();
  vpFeatureThetaU tu(vpFeatureThetaU::cdRc);
  tu.buildFrom(cdMc);
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(interactionType(sc.interaction)); // the example leaves the default, DESIRED
  task.addFeature(p, pd);
  task.addFeature(Z, Zd, vpFeaturePoint3D::selectZ());
  task.addFeature(tu); // s* = 0
  task.setLambda(sc.gain);
  return runLoop(sc, task, robot, cMo,
                 [&](const vpHomogeneousMatrix &c) {
                   point.track(c);
                   vpFeatureBuilder::create(p, point);
                   vpFeatureBuilder::create(Z, point);
                   vpHomogeneousMatrix m = cdMo * c.inverse();
                   tu.buildFrom(m);
                 },
                 csv);
}

// ---------------------------------------------------------------- JSON
std::string poseJson(const Pose &p)
{
  return "{\"translation\": " + vec(p.t) + ", \"thetau_deg\": " + vec(p.tu_deg) + "}";
}

void writeJson(const Scene &sc, std::ostream &o)
{
  o << "{\n  \"name\": \"" << sc.name << "\",\n";
  o << "  \"camera\": {\"fx\": 800, \"fy\": 800, \"cx\": 1000, \"cy\": 1000, \"width\": 2000, \"height\": 2000},\n";
  if (!sc.points.empty()) {
    o << "  \"points\": [";
    for (size_t i = 0; i < sc.points.size(); ++i)
      o << (i ? ",\n             " : "") << vec(sc.points[i]);
    o << "],\n";
  }
  o << "  \"features\": {\"type\": \"" << sc.family << "\"";
  if (sc.family == "lines") {
    o << ", \"lines\": [";
    for (size_t i = 0; i < sc.lines.size(); ++i)
      o << (i ? ",\n                                          " : "") << "[" << vec(sc.lines[i][0]) << ", "
        << vec(sc.lines[i][1]) << "]";
    o << "]";
  } else if (sc.family == "circle") {
    o << ", \"circle\": {\"center\": " << vec(sc.circle.center) << ", \"normal\": " << vec(sc.circle.normal)
      << ", \"radius\": " << num(sc.circle.radius) << "}";
  } else if (sc.family == "2half") {
    o << ", \"point\": " << sc.point_index;
  }
  o << "},\n";
  o << "  \"initial_pose\": " << poseJson(sc.initial) << ",\n";
  o << "  \"desired_pose\": " << poseJson(sc.desired) << ",\n";
  o << "  \"control\": {\"gain\": " << num(sc.gain) << ", \"dt\": " << num(sc.dt) << ", \"interaction\": \""
    << sc.interaction << "\", \"max_iterations\": " << sc.max_iterations << ", \"tolerance\": " << num(sc.tolerance)
    << "},\n";
  o << "  \"estimator\": {\"type\": \"true\"},\n";
  o << "  \"seed\": 1\n}\n";
}

// ---------------------------------------------------------------- scenes
std::vector<Scene> scenes()
{
  std::vector<Scene> v;
  const std::vector<Vec3> square25 = {{-0.25, -0.25, 0}, {0.25, -0.25, 0}, {0.25, 0.25, 0}, {-0.25, 0.25, 0}};
  {
    // servoSimuFourPoints2DPolarCamVelocityDisplay.cpp, the COMPLEX case
    Scene s;
    s.name = "polar-example";
    s.family = "polar";
    s.initial = {{0.2, 0.2, 3}, {0, 0, 0}};
    s.desired = {{0, 0, 2.5}, {45, 10, 30}};
    s.gain = 1;
    s.interaction = "current";
    s.l_cVe_eJe = true;
    s.points = square25;
    v.push_back(s);
  }
  {
    Scene s;
    s.name = "polar-other";
    s.family = "polar";
    s.initial = {{-0.15, 0.1, 2.2}, {-20, 15, -40}};
    s.desired = {{0.05, -0.05, 1.6}, {10, -15, 20}};
    s.gain = 0.5;
    s.interaction = "mean";
    s.points = {{-0.2, -0.15, 0}, {0.25, -0.2, 0.05}, {0.3, 0.2, 0}, {-0.1, 0.25, -0.08}, {0.05, 0.35, 0.1}};
    v.push_back(s);
  }
  {
    // servoSimuSquareLine2DCamVelocityDisplay.cpp
    Scene s;
    s.name = "lines-example";
    s.family = "lines";
    s.initial = {{0.2, 0.2, 1}, {45, 45, 125}};
    s.desired = {{0, 0, 1}, {0, 0, 0}};
    s.gain = 1;
    s.interaction = "current";
    s.line_planes = {{1, 0, 0, 0.05, 0, 0, 1, 0},
                     {0, 1, 0, 0.05, 0, 0, 1, 0},
                     {1, 0, 0, -0.05, 0, 0, 1, 0},
                     {0, 1, 0, -0.05, 0, 0, 1, 0}};
    // the same lines, each as two points P, Q with Q - P along N1 x N2
    s.lines = {{{{-0.05, 0.05, 0}, {-0.05, -0.05, 0}}},
               {{{-0.05, -0.05, 0}, {0.05, -0.05, 0}}},
               {{{0.05, 0.05, 0}, {0.05, -0.05, 0}}},
               {{{-0.05, 0.05, 0}, {0.05, 0.05, 0}}}};
    v.push_back(s);
  }
  {
    Scene s;
    s.name = "lines-other";
    s.family = "lines";
    s.initial = {{-0.05, 0.08, 0.9}, {20, -15, 40}};
    s.desired = {{0.02, -0.01, 0.7}, {5, -8, 10}};
    s.gain = 0.5;
    s.interaction = "mean";
    // a quadrilateral in z = 0 and one oblique line out of that plane
    s.lines = {{{{-0.08, -0.05, 0}, {0.1, -0.07, 0}}},
               {{{0.1, -0.07, 0}, {0.06, 0.09, 0}}},
               {{{0.06, 0.09, 0}, {-0.05, 0.06, 0}}},
               {{{-0.05, 0.06, 0}, {-0.08, -0.05, 0}}},
               {{{-0.03, -0.02, 0.05}, {0.04, 0.03, -0.04}}}};
    v.push_back(s);
  }
  {
    // servoSimuCircle2DCamVelocity.cpp
    Scene s;
    s.name = "circle-example";
    s.family = "circle";
    s.initial = {{0.1, 0.2, 2}, {0, 0, 0}};
    s.desired = {{0, 0, 1}, {0, 0, 0}};
    s.gain = 1;
    s.interaction = "desired"; // vpServo's default; the example does not set it
    // With DESIRED the interaction matrix has rank 3 here and ||e|| stalls at
    // 1.0827e-5 > tolerance: run the example's own 500 iterations (k = 0..499).
    s.max_iterations = 499;
    s.expect_converged = false;
    s.circle = {{0, 0, 0}, {0, 0, 1}, 0.1};
    v.push_back(s);
  }
  {
    Scene s;
    s.name = "circle-other";
    s.family = "circle";
    s.initial = {{0.12, -0.1, 1.6}, {15, -20, 25}};
    s.desired = {{0.03, 0.02, 0.9}, {-10, 12, 0}};
    s.gain = 0.6;
    s.interaction = "current";
    s.circle = {{0.03, -0.02, 0.01}, normalized({0.1, -0.2, 1}), 0.12};
    v.push_back(s);
  }
  {
    // example/moments/points/servoMomentPoints.cpp (vpSimulatorAfma6 replaced by vpSimulatorCamera)
    Scene s;
    s.name = "moments-example";
    s.family = "moments";
    s.initial = {{0.05, 0.1, 1.5}, {30, 20, -15}};
    s.desired = {{0, 0, 1}, {0, 0, 0}};
    s.gain = 1;
    s.dt = 0.01; // the example's vpSimulatorAfma6 samples at 10 ms (vpRobotWireFrameSimulator's default)
    s.interaction = "current";
    const double x[8] = {1, 3, 4, -1, -3, -2, -1, 1};
    const double y[8] = {0, 1, 4, 4, -2, -2, 1, 0};
    for (int i = 0; i < 8; ++i)
      s.points.push_back({x[i] / 20, y[i] / 20, 0.0});
    v.push_back(s);
  }
  {
    Scene s;
    s.name = "moments-other";
    s.family = "moments";
    s.initial = {{-0.06, 0.04, 1.2}, {-8, 6, 35}};
    s.desired = {{0.02, -0.03, 0.8}, {0, 0, 10}};
    s.gain = 0.6;
    s.interaction = "mean";
    // an L-shaped set (large third-order moments, so that alpha's sign rule is clear-cut)
    s.points = {{-0.07, -0.04, 0}, {0.13, -0.04, 0}, {0.13, -0.01, 0}, {-0.04, -0.01, 0},
                {-0.04, 0.08, 0}, {-0.07, 0.08, 0}, {0.03, -0.025, 0}};
    v.push_back(s);
  }
  {
    // servoSimu3D_cdMc_CamVelocity.cpp
    Scene s;
    s.name = "pbvs-example";
    s.family = "pbvs";
    s.initial = {{0.1, 0.2, 2}, {20, 10, 50}};
    s.desired = {{0, 0, 1}, {0, 0, 0}};
    s.gain = 1;
    s.interaction = "current";
    s.points = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}}; // display only
    v.push_back(s);
  }
  {
    Scene s;
    s.name = "pbvs-other";
    s.family = "pbvs";
    s.initial = {{-0.2, 0.15, 1.5}, {60, -90, 40}};
    s.desired = {{0.05, -0.05, 0.7}, {10, 0, -30}};
    s.gain = 0.4;
    s.interaction = "mean";
    s.points = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}}; // display only
    v.push_back(s);
  }
  {
    // servoSimuPoint2DhalfCamVelocity1.cpp
    Scene s;
    s.name = "2half-example";
    s.family = "2half";
    s.initial = {{0.1, 0.2, 2}, {20, 10, 50}};
    s.desired = {{0, 0, 1}, {0, 0, 0}};
    s.gain = 1;
    s.interaction = "desired"; // vpServo's default; the example does not set it
    s.points = {{0, 0, 0}};
    s.point_index = 0;
    v.push_back(s);
  }
  {
    Scene s;
    s.name = "2half-other";
    s.family = "2half";
    s.initial = {{0.15, -0.1, 1.8}, {-25, 30, 60}};
    s.desired = {{0.0, 0.02, 0.9}, {5, -10, 15}};
    s.gain = 0.5;
    s.interaction = "current";
    s.points = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.08, 0.06, 0.05}, {-0.1, 0.1, 0}};
    s.point_index = 2;
    v.push_back(s);
  }
  return v;
}

} // namespace

int main(int argc, char **argv)
{
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " OUTDIR [SCENE...]\n";
    return 2;
  }
  const std::string out = argv[1];
  std::vector<std::string> wanted(argv + 2, argv + argc);
  int status = 0;
  for (const Scene &sc : scenes()) {
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), sc.name) == wanted.end())
      continue;
    try {
      std::ofstream csv(out + "/" + sc.name + ".trace.csv");
      std::ofstream js(out + "/" + sc.name + ".json");
      if (!csv || !js)
        throw std::runtime_error("cannot write in " + out);
      writeJson(sc, js);
      Result r;
      if (sc.family == "polar")
        r = runPolar(sc, csv);
      else if (sc.family == "lines")
        r = runLines(sc, csv);
      else if (sc.family == "circle")
        r = runCircle(sc, csv);
      else if (sc.family == "moments")
        r = runMoments(sc, csv);
      else if (sc.family == "pbvs")
        r = runPbvs(sc, csv);
      else if (sc.family == "2half")
        r = run2half(sc, csv);
      std::cout << std::setprecision(6) << sc.name << ": rows " << r.rows << ", m " << r.m << ", final ||e|| "
                << r.final_error << (r.converged ? " (converged)" : " (NOT converged)") << ", max |x|,|y| "
                << r.max_abs_xy << ", min Z " << r.min_z;
      if (sc.family == "lines")
        std::cout << ", P x Q rule vs ViSP (rho, theta): " << r.check;
      std::cout << "\n";
      if (r.converged != sc.expect_converged) {
        std::cout << sc.name << ": UNEXPECTED " << (r.converged ? "convergence" : "non-convergence") << "\n";
        status = 1;
      }
    } catch (const vpException &e) {
      std::cerr << sc.name << ": ViSP: " << e.getMessage() << "\n";
      status = 1;
    } catch (const std::exception &e) {
      std::cerr << sc.name << ": " << e.what() << "\n";
      status = 1;
    }
  }
  return status;
}
