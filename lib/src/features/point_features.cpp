#include "ibvs/features/point_features.hpp"

#include <cmath>

namespace ibvs {

Mat26 polar_interaction(double rho, double theta, double Z) {
  const double c = std::cos(theta), s = std::sin(theta), rho2 = rho * rho;
  Mat26 L;
  L << -c / Z, -s / Z, rho / Z, (1 + rho2) * s, -(1 + rho2) * c, 0,  //
      s / (rho * Z), -c / (rho * Z), 0, c / rho, s / rho, -1;
  return L;
}

Mat26 sphere_interaction(double phi, double theta, double R) {
  // X = R (st cp, st sp, ct); dphi/dX and dtheta/dX are the rows of the
  // spherical-coordinate Jacobian's inverse; dX/dt = [-I, [X]x] v.
  const double cp = std::cos(phi), sp = std::sin(phi), ct = std::cos(theta), st = std::sin(theta);
  Mat26 L;
  L << sp / (R * st), -cp / (R * st), 0, cp * ct / st, sp * ct / st, -1,  //
      -cp * ct / R, -sp * ct / R, st / R, sp, -cp, 0;
  return L;
}

}  // namespace ibvs
