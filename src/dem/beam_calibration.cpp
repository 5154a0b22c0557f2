#include "dem/beam_calibration.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "dem/beam_statics.h"
#include "electric/components.h"

namespace ohm {

ElasticModuli tension_test(const Domain& d, const BeamModel& beams, double strain) {
  // Only the largest bonded piece carries load: rattlers and loose clusters
  // (no stiffness against rigid motion) are held in place and left out.
  const Components parts = connected_components(d.bonds, d.count());
  std::vector<std::size_t> size(parts.count, 0);
  for (index_t c : parts.id) ++size[c];
  const index_t body = static_cast<index_t>(std::max_element(size.begin(), size.end()) - size.begin());
  auto in_body = [&](index_t i) { return parts.id[i] == body; };
  auto body_part = [&](ElementSet s) {
    std::erase_if(s.elements, [&](index_t i) { return !in_body(i); });
    return s;
  };
  const ElementSet bottom = body_part(face_elements(d, Face::zmin)), top = body_part(face_elements(d, Face::zmax));
  if (bottom.elements.size() < 2 || top.elements.empty())
    throw InputError("tension test: faces zmin and zmax must hold elements (found " +
                     std::to_string(bottom.elements.size()) + " and " + std::to_string(top.elements.size()) + ")");
  auto mean_z = [&](const ElementSet& s) {
    double z = 0.0;
    for (index_t i : s.elements) z += d.z[i];
    return z / static_cast<double>(s.elements.size());
  };
  const double h = mean_z(top) - mean_z(bottom);
  const double stretch = strain * h;

  std::vector<Support> supports;
  for (index_t i : bottom.elements) supports.push_back({i, 2, 0.0});
  for (index_t i : top.elements) supports.push_back({i, 2, stretch});
  // No rigid motion: the first zmin element pinned in x and y, the zmin
  // element farthest from it in the direction normal to their line.
  const index_t pin = bottom.elements.front();
  index_t far = bottom.elements.back();
  for (index_t i : bottom.elements)
    if ((d.position(i) - d.position(pin)).head<2>().norm() > (d.position(far) - d.position(pin)).head<2>().norm())
      far = i;
  const Vec3 line = (d.position(far) - d.position(pin)).normalized();
  supports.push_back({pin, 0, 0.0});
  supports.push_back({pin, 1, 0.0});
  supports.push_back({far, std::abs(line.x()) > std::abs(line.y()) ? 1 : 0, 0.0});
  ElasticModuli result;
  for (std::size_t i = 0; i < d.count(); ++i) {
    if (in_body(static_cast<index_t>(i))) continue;
    ++result.left_out;
    for (int dof = 0; dof < 6; ++dof) supports.push_back({static_cast<index_t>(i), dof, 0.0});
  }

  const auto k = beam_network_stiffness(d, beams);
  const StaticSolution s = solve_statics(k, supports, Eigen::VectorXd::Zero(k.rows()));

  double force = 0.0;
  for (index_t i : top.elements) force += s.reaction[dof_index(i, 2)];
  const Vec3 extent = d.container_bounds.extent();
  const double area = d.container_volume / extent.z();
  const Vec3 axis = 0.5 * (d.container_bounds.min + d.container_bounds.max);

  // u_r = eps_r r over the middle half (away from the ends' constraints).
  double ur_r = 0.0, r_r = 0.0;
  for (std::size_t i = 0; i < d.count(); ++i) {
    const double zeta = (d.z[i] - d.container_bounds.min.z()) / extent.z();
    if (zeta < 0.25 || zeta > 0.75 || !in_body(static_cast<index_t>(i))) continue;
    const Eigen::Vector2d r(d.x[i] - axis.x(), d.y[i] - axis.y());
    const Eigen::Vector2d u(s.displacement[dof_index(static_cast<index_t>(i), 0)],
                            s.displacement[dof_index(static_cast<index_t>(i), 1)]);
    ur_r += u.dot(r);
    r_r += r.squaredNorm();
  }
  result.young = force / area / strain;
  result.poisson = -(ur_r / r_r) / strain;
  return result;
}

BeamCalibration calibrate_beams(const Domain& d, const ElasticModuli& target, double micro_poisson) {
  if (!(target.young > 0.0) || !std::isfinite(target.young))
    throw InputError("beam calibration: the target young must be positive, got " + std::to_string(target.young));
  if (!(target.poisson > -1.0 && target.poisson < 0.5))
    throw InputError("beam calibration: the target poisson must lie in (-1, 0.5), got " +
                     std::to_string(target.poisson));
  BeamCalibration c;
  c.beams.young = 1.0;  // nu does not depend on it
  c.beams.poisson = micro_poisson;
  ElasticModuli unit;  // the last tension test, at E_mu = 1 and the last ratio tried
  auto poisson_at = [&](double ratio) {
    c.beams.radius_ratio = ratio;
    ++c.tension_tests;
    unit = tension_test(d, c.beams);
    return unit.poisson - target.poisson;
  };
  double lo = 0.05, hi = 1.5;
  double f_lo = poisson_at(lo), f_hi = poisson_at(hi);
  if (f_lo * f_hi > 0.0)
    throw InputError("beam calibration: poisson " + std::to_string(target.poisson) +
                     " is out of reach of this domain: radius ratios 0.05 .. 1.5 give " +
                     std::to_string(f_lo + target.poisson) + " .. " + std::to_string(f_hi + target.poisson));
  // Regula falsi with the Illinois correction on the bracket: nu(ratio) is
  // smooth and monotone where measured (README), so a few tests suffice;
  // the bracket keeps the search safe if it is not.
  double ratio = lo;
  int side = 0;
  for (int iteration = 0; iteration < 60; ++iteration) {
    ratio = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    const double f = poisson_at(ratio);
    if (std::abs(f) < 1e-5 || hi - lo < 1e-9) break;
    if ((f < 0.0) == (f_lo < 0.0)) {
      lo = ratio, f_lo = f;
      if (side == -1) f_hi *= 0.5;
      side = -1;
    } else {
      hi = ratio, f_hi = f;
      if (side == +1) f_lo *= 0.5;
      side = +1;
    }
  }
  // The search ended on `ratio`, so `unit` is its test: E_mu follows from it.
  c.beams.young = target.young / unit.young;
  c.reached = tension_test(d, c.beams);
  c.tension_tests += 1;
  return c;
}

}  // namespace ohm
