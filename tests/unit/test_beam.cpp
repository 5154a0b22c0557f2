// Cohesive beam bonds and the bonded DEM loop (issue 9): the two-element beam
// against Euler-Bernoulli theory in each mode, a cantilever relaxed to its
// static deflection, objectivity, conservation of momentum and energy, the
// stable step against the true highest frequency, thread independence.
#include <omp.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "core/parallel_for.h"
#include "dem/beam_calibration.h"
#include "dem/beam_statics.h"
#include "dem/bonded_mechanics.h"
#include "electric/components.h"
#include "electric/electric_solve.h"
#include "geometry/box.h"
#include "packing/lattice.h"
#include "test_domains.h"

using namespace ohm;

namespace {

constexpr double radius = 1e-4, length = 2 * radius;  // two touching elements
constexpr double density = 7900;

BeamModel steel_beams() {
  BeamModel m;
  m.young = 200e9;
  m.radius_ratio = 0.6;
  m.poisson = 0.3;
  return m;
}

Domain pair_along_z() {
  Domain d;
  Material steel;
  steel.density = density;
  d.materials = {steel};
  d.add_element(Vec3::Zero(), radius, 0);
  d.add_element(Vec3(0, 0, length), radius, 0);
  d.bonds.first = {0};
  d.bonds.second = {1};
  d.bonds.length = {length};
  d.bonds.build_adjacency(2);
  return d;
}

Domain cubic_bar(int nx, int ny, int nz) {
  Domain d = test::cubic_block(nx, ny, nz, 2 * radius);
  d.materials[0].density = density;
  return d;
}

// Touching spheres on an FCC lattice filling a box of a x b x c radii.
Domain fcc_box(int a, int b, int c) {
  LatticeParameters p;
  p.spacing = 2 * radius;
  p.arrangement = Arrangement::fcc;
  p.shape = std::make_shared<Box>(Vec3::Zero(), Vec3(a * radius, b * radius, c * radius));
  p.material.density = density;
  return make_lattice(p);
}

double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

// The second element's loads after moving it by `shift` and turning it by `theta`.
struct PairLoads {
  Vec3 force_second, moment_first, moment_second;
};
PairLoads pair_loads(const Vec3& shift, const Vec3& theta) {
  BondedMechanics m(pair_along_z(), steel_beams());
  m.x[1] += shift.x(), m.y[1] += shift.y(), m.z[1] += shift.z();
  m.rotate(1, theta);
  m.compute_forces();
  return {m.force(1), m.moment(0), m.moment(1)};
}

Vec3 linear_momentum(const BondedMechanics& m) {
  Vec3 p = Vec3::Zero();
  for (std::size_t i = 0; i < m.count(); ++i) p += m.mass[i] * m.velocity(i);
  return p;
}
Vec3 angular_momentum(const BondedMechanics& m) {
  Vec3 l = Vec3::Zero();
  for (std::size_t i = 0; i < m.count(); ++i)
    l += m.mass[i] * m.position(i).cross(m.velocity(i)) + m.inertia[i] * m.angular_velocity(i);
  return l;
}

// Random velocities, angular velocities and a small random strain.
void shake(BondedMechanics& m, double speed, double strain, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < m.count(); ++i) {
    m.vx[i] = speed * u(rng), m.vy[i] = speed * u(rng), m.vz[i] = speed * u(rng);
    const double spin = speed / radius;
    m.wx[i] = spin * u(rng), m.wy[i] = spin * u(rng), m.wz[i] = spin * u(rng);
    m.x[i] += strain * radius * u(rng), m.y[i] += strain * radius * u(rng), m.z[i] += strain * radius * u(rng);
    m.rotate(i, strain * Vec3(u(rng), u(rng), u(rng)));
  }
  m.compute_forces();
}

// M^-1/2 per dof: 1 / sqrt(m) for displacements, 1 / sqrt(J) for rotations.
Eigen::VectorXd mass_scale(const BondedMechanics& m) {
  Eigen::VectorXd scale(6 * m.count());
  for (Eigen::Index c = 0; c < scale.size(); ++c)
    scale(c) = 1.0 / std::sqrt((c % 6) < 3 ? m.mass[c / 6] : m.inertia[c / 6]);
  return scale;
}

// The stiffness matrix scaled by masses and inertias, M^-1/2 K M^-1/2, by
// central differences of the loads about the rest state (6 dofs per element:
// displacement, then rotation vector).
Eigen::MatrixXd scaled_stiffness(BondedMechanics& m, double h_length, double h_angle) {
  const std::size_t n = m.count(), dofs = 6 * n;
  Eigen::MatrixXd k(dofs, dofs);
  auto loads = [&](Eigen::VectorXd& out) {
    m.compute_forces();
    for (std::size_t i = 0; i < n; ++i) {
      out.segment<3>(6 * i) = m.force(i);
      out.segment<3>(6 * i + 3) = m.moment(i);
    }
  };
  Eigen::VectorXd plus(dofs), minus(dofs);
  for (std::size_t c = 0; c < dofs; ++c) {
    const std::size_t i = c / 6, axis = c % 3;
    const bool turn = (c % 6) >= 3;
    const double h = turn ? h_angle : h_length;
    const auto qw = m.qw[i], qx = m.qx[i], qy = m.qy[i], qz = m.qz[i];
    std::vector<double>* p[3] = {&m.x, &m.y, &m.z};
    for (int sign : {+1, -1}) {
      if (turn) {
        m.rotate(i, sign * h * Vec3::Unit(static_cast<int>(axis)));
      } else {
        (*p[axis])[i] += sign * h;
      }
      loads(sign > 0 ? plus : minus);
      m.qw[i] = qw, m.qx[i] = qx, m.qy[i] = qy, m.qz[i] = qz;
      if (!turn) (*p[axis])[i] -= sign * h;
    }
    k.col(static_cast<Eigen::Index>(c)) = -(plus - minus) / (2 * h);
  }
  const Eigen::VectorXd scale = mass_scale(m);
  return scale.asDiagonal() * k * scale.asDiagonal();
}

}  // namespace

TEST_CASE("beam stiffness is that of a circular Euler-Bernoulli beam of radius ratio x mean radius",
          "[beam]") {
  const BeamModel b = steel_beams();
  const BeamStiffness k = beam_stiffness(b, 1e-4, 2e-4, 3e-4);
  const double r = 0.6 * 1.5e-4, area = M_PI * r * r, second_moment = M_PI * std::pow(r, 4) / 4;
  CHECK(relative(k.axial, 200e9 * area / 3e-4) < 1e-14);
  CHECK(relative(k.bending, 200e9 * second_moment / 3e-4) < 1e-14);
  CHECK(relative(k.torsion, 200e9 / 2.6 * 2 * second_moment / 3e-4) < 1e-14);
  BeamModel bad = b;
  bad.radius_ratio = -1;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("radius_ratio"));
  bad = b;
  bad.young = std::nan("");
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("young"));
}

TEST_CASE("a two-element beam answers as Euler-Bernoulli theory in each mode", "[beam]") {
  const BeamStiffness k = beam_stiffness(steel_beams(), radius, radius, length);
  const double ei = k.bending * length;  // E I
  const double L = length;
  // Small deformations: the co-rotational beam differs from the linear one
  // by terms of relative order (d / L)^2 = 1e-8.
  const double d = 1e-4 * L, theta = 1e-4, tol = 1e-6;

  SECTION("axial: F = E A d / L, exactly, and no moment") {
    const PairLoads p = pair_loads(Vec3(0, 0, d), Vec3::Zero());
    CHECK(relative(p.force_second.z(), -k.axial * d) < 1e-9);
    CHECK(p.force_second.head<2>().norm() == 0.0);
    CHECK(p.moment_first.norm() == 0.0);
    CHECK(p.moment_second.norm() == 0.0);
  }
  SECTION("lateral offset, ends held square: F = 12 E I d / L^3, M = 6 E I d / L^2 at both ends") {
    const PairLoads p = pair_loads(Vec3(d, 0, 0), Vec3::Zero());
    CHECK(relative(p.force_second.x(), -12 * ei * d / (L * L * L)) < tol);
    CHECK(relative(p.moment_first.y(), 6 * ei * d / (L * L)) < tol);
    CHECK(relative(p.moment_second.y(), 6 * ei * d / (L * L)) < tol);
    CHECK(std::abs(p.moment_first.x()) + std::abs(p.moment_first.z()) < 1e-12 * ei * d / (L * L));
  }
  SECTION("end rotation: M = 4 E I theta / L there, 2 E I theta / L at the other end, F = 6 E I theta / L^2") {
    const PairLoads p = pair_loads(Vec3::Zero(), Vec3(0, theta, 0));
    CHECK(relative(p.moment_second.y(), -4 * ei * theta / L) < tol);
    CHECK(relative(p.moment_first.y(), -2 * ei * theta / L) < tol);
    CHECK(relative(p.force_second.x(), 6 * ei * theta / (L * L)) < tol);
  }
  SECTION("torsion: M = G J psi / L, opposite at the two ends, no bending") {
    const PairLoads p = pair_loads(Vec3::Zero(), Vec3(0, 0, theta));
    CHECK(relative(p.moment_second.z(), -k.torsion * theta) < tol);
    CHECK(relative(p.moment_first.z(), k.torsion * theta) < tol);
    CHECK(p.moment_second.head<2>().norm() < 1e-12 * k.torsion * theta);
    CHECK(p.force_second.norm() < 1e-12 * k.torsion * theta / L);
  }
}

TEST_CASE("a cantilever pair under a tip force settles at P L^3 / 3EI and P L^2 / 2EI", "[beam]") {
  BondedMechanics m(pair_along_z(), steel_beams());
  const double ei = m.stiffness(0).bending * length;
  const double tip = 1e-4 * length;  // deflection small against L
  const double force = 3 * ei * tip / std::pow(length, 3);
  m.fix({{0}, "clamped end"});
  m.applied_fx[1] = force;
  // Damping near critical for the slow (deflection) mode, then relax.
  const double slow = std::sqrt(3 * ei / std::pow(length, 3) / m.mass[1]);
  m.set_damping(slow);
  CHECK_THROWS_WITH(m.set_damping(-1.0), Catch::Contains("damping must be zero or positive"));
  m.compute_forces();
  const double dt = 0.5 * m.stable_time_step();
  for (int s = 0; s < static_cast<int>(60 / (slow * dt)); ++s) m.step(dt);
  CHECK(relative(m.displacement(1).x(), tip) < 1e-5);
  const Eigen::Quaterniond q(m.qw[1], m.qx[1], m.qy[1], m.qz[1]);
  const Vec3 tangent = q * Vec3::UnitZ();
  CHECK(relative(std::atan2(tangent.x(), tangent.z()), force * length * length / (2 * ei)) < 1e-5);
  CHECK(m.velocity(1).norm() < 1e-9 * tip * slow);
}

TEST_CASE("beam loads are objective: rigid motions store nothing and rotate the loads", "[beam]") {
  BondedMechanics m(cubic_bar(2, 2, 3), steel_beams());
  shake(m, 0.0, 1e-3, 7);
  std::vector<Vec3> f(m.count()), t(m.count());
  for (std::size_t i = 0; i < m.count(); ++i) f[i] = m.force(i), t[i] = m.moment(i);
  double scale = 0.0;
  for (std::size_t i = 0; i < m.count(); ++i) scale = std::max(scale, f[i].norm());

  const Vec3 turn(0.3, -1.1, 0.7), shift(1e-3, -2e-3, 5e-4);  // rad, m
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(turn.norm(), turn.normalized()).toRotationMatrix();
  for (std::size_t i = 0; i < m.count(); ++i) {
    const Vec3 p = rotation * m.position(i) + shift;
    m.x[i] = p.x(), m.y[i] = p.y(), m.z[i] = p.z();
    m.rotate(i, turn);
  }
  m.compute_forces();
  double force_error = 0.0, moment_error = 0.0, moment_scale = 0.0;
  for (std::size_t i = 0; i < m.count(); ++i) {
    force_error = std::max(force_error, (m.force(i) - rotation * f[i]).norm());
    moment_error = std::max(moment_error, (m.moment(i) - rotation * t[i]).norm());
    moment_scale = std::max(moment_scale, t[i].norm());
  }
  CHECK(force_error < 1e-8 * scale);  // round-off of 1e-3 strains: ~1e-13 / 1e-3
  CHECK(moment_error < 1e-8 * moment_scale);

  // A rigid motion of the rest state: no load at all.
  BondedMechanics rest(cubic_bar(2, 2, 3), steel_beams());
  for (std::size_t i = 0; i < rest.count(); ++i) {
    const Vec3 p = rotation * rest.position(i) + shift;
    rest.x[i] = p.x(), rest.y[i] = p.y(), rest.z[i] = p.z();
    rest.rotate(i, turn);
  }
  rest.compute_forces();
  for (std::size_t i = 0; i < rest.count(); ++i) {
    CHECK(rest.force(i).norm() < 1e-10 * scale);
    CHECK(rest.moment(i).norm() < 1e-10 * moment_scale);
  }
}

TEST_CASE("a free bonded body conserves linear and angular momentum to round-off", "[beam]") {
  BondedMechanics m(cubic_bar(3, 3, 6), steel_beams());
  shake(m, 1e-2, 1e-3, 11);
  const Vec3 p0 = linear_momentum(m), l0 = angular_momentum(m);
  double p_scale = 0.0, l_scale = 0.0;
  for (std::size_t i = 0; i < m.count(); ++i) {
    p_scale += m.mass[i] * m.velocity(i).norm();
    l_scale += m.mass[i] * m.position(i).norm() * m.velocity(i).norm() + m.inertia[i] * m.angular_velocity(i).norm();
  }
  const double dt = 0.5 * m.stable_time_step();
  for (int s = 0; s < 2000; ++s) m.step(dt);
  CHECK((linear_momentum(m) - p0).norm() < 1e-12 * p_scale);
  CHECK((angular_momentum(m) - l0).norm() < 1e-12 * l_scale);
}

TEST_CASE("the stable step bound lies below the true limit 2 / omega_max, and not far below", "[beam]") {
  const Domain d = fcc_box(8, 8, 12);
  REQUIRE(d.count() > 30);
  BondedMechanics m(d, steel_beams());
  const Eigen::MatrixXd a = scaled_stiffness(m, 1e-7 * radius, 1e-7);
  // The linearised beam network is conservative: its stiffness is symmetric.
  CHECK((a - a.transpose()).norm() < 1e-6 * a.norm());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (a + a.transpose()));
  const Eigen::VectorXd lambda = eigen.eigenvalues();
  const double top = lambda.maxCoeff();
  // Six rigid motions, nothing negative (the rest state is stable).
  CHECK(lambda.minCoeff() > -1e-6 * top);
  CHECK(std::count_if(lambda.begin(), lambda.end(), [&](double l) { return l < 1e-6 * top; }) == 6);
  const double exact = 2.0 / std::sqrt(top);
  INFO("bound " << m.stable_time_step() << " s, true limit " << exact << " s");
  CHECK(m.stable_time_step() <= exact);
  CHECK(m.stable_time_step() > 0.25 * exact);

  // Velocity Verlet at 0.99 of the true limit stays bounded; at 1.01 it grows.
  for (double factor : {0.99, 1.01}) {
    BondedMechanics run(d, steel_beams());
    shake(run, 1e-3, 0.0, 3);
    const double e0 = run.energy().total();
    double largest = e0;
    for (int s = 0; s < 3000; ++s) {
      run.step(factor * exact, true);
      if (s % 10 == 0) largest = std::max(largest, run.energy().total());
    }
    INFO("step " << factor << " x limit: largest energy / start " << largest / e0);
    if (factor < 1)
      CHECK(largest < 50 * e0);
    else
      CHECK(largest > 1e6 * e0);
  }
  BondedMechanics refused(d, steel_beams());
  CHECK_THROWS_WITH(refused.step(1.01 * refused.stable_time_step()), Catch::Contains("stable limit"));
}

TEST_CASE("an undamped vibrating bonded bar keeps its energy: no drift, an O(dt^2) offset", "[beam]") {
  // An axial and a bending wave, from rest positions. Velocity Verlet keeps
  // a shadow energy: the mean of E - E0 settles at an offset of order
  // (omega dt)^2 and stays there; a force that is not the gradient of the
  // strain energy would make it drift.
  auto offsets = [](double fraction) {
    BondedMechanics m(cubic_bar(3, 3, 12), steel_beams());
    for (std::size_t i = 0; i < m.count(); ++i) {
      const double s = M_PI * m.z[i] / (24 * radius);
      m.vz[i] = 0.1 * std::sin(s);
      m.vx[i] = 0.05 * std::sin(2 * s);
    }
    m.compute_forces();
    const double dt = fraction * m.stable_time_step();
    const double e0 = m.energy().total();
    std::vector<double> mean;  // of (E - E0) / E0 over blocks of 10000 steps
    double worst = 0.0;
    for (int block = 0; block < 4; ++block) {
      double sum = 0.0;
      for (int s = 0; s < 10000; ++s) {
        m.step(dt);
        if (s % 10 != 0) continue;
        const double e = (m.energy().total() - e0) / e0;
        sum += e;
        worst = std::max(worst, std::abs(e));
      }
      mean.push_back(sum / 1000);
    }
    mean.push_back(worst);
    return mean;
  };
  const auto half = offsets(0.5), quarter = offsets(0.25);
  INFO("block means at 0.5 of the bound: " << half[0] << " " << half[1] << " " << half[2] << " " << half[3]
                                          << ", at 0.25: " << quarter[0] << " ... " << quarter[3]);
  for (int block = 1; block < 4; ++block) {
    CHECK(std::abs(half[block] - half[0]) < 1e-6);  // measured: 2e-7 over 160 000 steps
    CHECK(std::abs(quarter[block] - quarter[0]) < 1e-6);
  }
  CHECK(half[4] < 1e-2);
  const double order = half[0] / quarter[0];  // 4 for an O(dt^2) offset
  CHECK(order > 3.6);
  CHECK(order < 4.4);
}

TEST_CASE("the bonded loop is the same bit for bit on 1 and 2 threads", "[beam]") {
  const ShareEveryLoop share;  // short loops too run on both threads
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    BondedMechanics m(cubic_bar(4, 4, 10), steel_beams());
    shake(m, 1e-2, 1e-3, 13);
    const double dt = 0.8 * m.stable_time_step();
    for (int s = 0; s < 300; ++s) m.step(dt);
    std::vector<double> state = m.x;
    for (auto* v : {&m.y, &m.z, &m.qw, &m.qx, &m.qy, &m.qz, &m.wx, &m.vz}) state.insert(state.end(), v->begin(), v->end());
    state.push_back(m.energy().total());
    return state;
  };
  const auto one = run(1), two = run(2);
  omp_set_num_threads(2);
  CHECK(one == two);
}

TEST_CASE("the assembled beam stiffness is the finite-difference stiffness of the loop's loads", "[beam]") {
  const Domain d = fcc_box(6, 6, 8);
  BondedMechanics m(d, steel_beams());
  const Eigen::MatrixXd fd = scaled_stiffness(m, 1e-7 * radius, 1e-7);
  const Eigen::VectorXd scale = mass_scale(m);
  const Eigen::MatrixXd assembled =
      scale.asDiagonal() * Eigen::MatrixXd(beam_network_stiffness(d, steel_beams())) * scale.asDiagonal();
  CHECK((assembled - fd).norm() < 1e-6 * assembled.norm());  // central differences at 1e-7: ~1e-8
}

TEST_CASE("a clamped chain of beams: tip deflection P L^3 / 3EI, stretch F L / EA, twist T L / GJ", "[beam]") {
  // Nine beams in a line along an oblique direction, element 0 clamped.
  const Vec3 along = Vec3(1, 2, 2) / 3, across = Vec3(2, -2, 1) / 3;
  Domain d;
  Material steel;
  steel.density = density;
  d.materials = {steel};
  const int n = 10;
  for (int i = 0; i < n; ++i) d.add_element(i * length * along, radius, 0);
  for (int i = 0; i + 1 < n; ++i) {
    d.bonds.first.push_back(i), d.bonds.second.push_back(i + 1), d.bonds.length.push_back(length);
  }
  d.bonds.build_adjacency(n);
  const BeamStiffness k = beam_stiffness(steel_beams(), radius, radius, length);
  const double span = (n - 1) * length, ea = k.axial * length, ei = k.bending * length, gj = k.torsion * length;
  const auto stiffness = beam_network_stiffness(d, steel_beams());
  std::vector<Support> clamp;
  for (int dof = 0; dof < 6; ++dof) clamp.push_back({0, dof, 0.0});
  Eigen::VectorXd loads = Eigen::VectorXd::Zero(6 * n);
  const double p_lateral = 1.0, f_axial = 2.0, torque = 1e-4;
  loads.segment<3>(6 * (n - 1)) = p_lateral * across + f_axial * along;
  loads.segment<3>(6 * (n - 1) + 3) = torque * along;
  const StaticSolution s = solve_statics(stiffness, clamp, loads);
  const Vec3 tip = s.displacement.segment<3>(6 * (n - 1)), turn = s.displacement.segment<3>(6 * (n - 1) + 3);
  // Two-node beam elements are exact for end loads.
  CHECK(relative(tip.dot(across), p_lateral * std::pow(span, 3) / (3 * ei)) < 1e-9);
  CHECK(relative(tip.dot(along), f_axial * span / ea) < 1e-9);
  CHECK(relative(turn.dot(along), torque * span / gj) < 1e-9);
  CHECK(relative(turn.norm() * turn.normalized().dot(along.cross(across)),
                 p_lateral * span * span / (2 * ei)) < 1e-9);
  // The clamp carries the whole load.
  CHECK((s.reaction.segment<3>(0) + loads.segment<3>(6 * (n - 1))).norm() < 1e-9 * p_lateral);

  // The same chain relaxed by the damped loop reaches the same state.
  BondedMechanics m(d, steel_beams());
  m.fix({{0}, "clamped end"});
  // Small: the axial tension stiffens bending by ~F / P_euler (1.3e-3 at the
  // static loads, which linear statics leaves out).
  const Vec3 f = 1e-8 * loads.segment<3>(6 * (n - 1));
  m.applied_fx[n - 1] = f.x(), m.applied_fy[n - 1] = f.y(), m.applied_fz[n - 1] = f.z();
  const double slow = std::sqrt(3 * ei / std::pow(span, 3) / (n * m.mass[0]));
  m.set_damping(2 * slow);
  m.compute_forces();
  const double dt = 0.9 * m.stable_time_step();
  for (int step = 0; step < static_cast<int>(40 / (slow * dt)); ++step) m.step(dt);
  INFO("relaxed tip off by " << (m.displacement(n - 1) - 1e-8 * tip).norm() / (1e-8 * tip.norm()));
  CHECK((m.displacement(n - 1) - 1e-8 * tip).norm() < 1e-6 * 1e-8 * tip.norm());
  Eigen::VectorXd none = Eigen::VectorXd::Zero(6 * n);
  CHECK_THROWS_WITH(solve_statics(stiffness, {}, none), Catch::Contains("rigid body"));
}

TEST_CASE("tension of a simple-cubic bar: E = E_mu pi r_mu^2 / s^2 and nu = 0, exactly", "[beam]") {
  const Domain d = cubic_bar(3, 3, 8);
  const ElasticModuli e = tension_test(d, steel_beams());
  const double r_mu = 0.6 * radius, s = 2 * radius;
  CHECK(relative(e.young, 200e9 * M_PI * r_mu * r_mu / (s * s)) < 1e-9);
  CHECK(std::abs(e.poisson) < 1e-9);
}

TEST_CASE("calibration reaches a target E and nu on a packing, reproducibly", "[beam]") {
  const Domain d = test::packed_cylinder(1000);
  const ElasticModuli target{210e9, 0.3};  // AISI 304L
  const BeamCalibration c = calibrate_beams(d, target);
  INFO("radius ratio " << c.beams.radius_ratio << ", E_mu " << c.beams.young << " Pa, " << c.tension_tests
                       << " tension tests, " << c.reached.left_out << " elements left out");
  CHECK(relative(c.reached.young, target.young) < 1e-9);  // E is linear in E_mu
  CHECK(std::abs(c.reached.poisson - target.poisson) < 1e-5);
  CHECK(c.tension_tests < 20);
  // The same domain and target give the same beams, bit for bit.
  const BeamCalibration again = calibrate_beams(d, target);
  CHECK(again.beams.young == c.beams.young);
  CHECK(again.beams.radius_ratio == c.beams.radius_ratio);
  // nu does not depend on E_mu; E is proportional to it.
  BeamModel doubled = c.beams;
  doubled.young *= 2;
  const ElasticModuli e2 = tension_test(d, doubled);
  CHECK(relative(e2.young, 2 * c.reached.young) < 1e-12);
  CHECK(std::abs(e2.poisson - c.reached.poisson) < 1e-12);
  // A target out of reach names the range the domain can give.
  CHECK_THROWS_WITH(calibrate_beams(d, {210e9, -0.5}), Catch::Contains("out of reach") && Catch::Contains(" .. "));
}

TEST_CASE("a beam breaks at its strength in tension and in bending, and carries nothing after", "[beam]") {
  BeamModel model = steel_beams();
  model.strength = 100e6;
  const BeamStiffness k = beam_stiffness(model, radius, radius, length);
  const double r_mu = k.section_radius;
  // sigma = N / A = E d / L in tension; sigma = r M / I = 6 E r d / L^2 for an offset d.
  const double stretch_limit = model.strength * length / model.young;
  const double offset_limit = model.strength * length * length / (6 * model.young * r_mu);
  auto loaded = [&](const Vec3& shift) {
    BondedMechanics m(pair_along_z(), model);
    m.x[1] += shift.x(), m.z[1] += shift.z();
    m.compute_forces();
    return std::pair{m.intact(0), m.force(1).norm()};
  };
  CHECK(loaded(Vec3(0, 0, 0.999 * stretch_limit)).first);
  CHECK(!loaded(Vec3(0, 0, 1.001 * stretch_limit)).first);
  CHECK(loaded(Vec3(0, 0, 1.001 * stretch_limit)).second == 0.0);
  CHECK(loaded(Vec3(0.999 * offset_limit, 0, 0)).first);
  CHECK(!loaded(Vec3(1.001 * offset_limit, 0, 0)).first);
  CHECK(loaded(Vec3(0, 0, -10 * stretch_limit)).first);  // compression opens no crack

  // Broken for good: back at rest, and pushed in again, it carries nothing.
  BondedMechanics m(pair_along_z(), model);
  m.z[1] += 1.001 * stretch_limit;
  m.compute_forces();
  REQUIRE(m.broken_count() == 1);
  m.z[1] = length - stretch_limit;
  m.compute_forces();
  CHECK(m.force(1).norm() == 0.0);
  CHECK(m.moment(0).norm() == 0.0);
  CHECK(m.energy().strain == 0.0);
}

TEST_CASE("a bar pulled apart breaks in two: once relaxed nothing is loaded, and it is an open circuit", "[beam]") {
  BeamModel model = steel_beams();
  model.strength = 50e6;
  const Domain d = cubic_bar(2, 2, 10);
  BondedMechanics m(d, model);
  const ElementSet bottom = face_elements(d, Face::zmin), top = face_elements(d, Face::zmax);
  m.fix(bottom);
  m.drive(top, Vec3(0, 0, 0.05));  // 13 wave crossings to the breaking strain: near quasi-static
  m.set_damping(1e6);  // below 2 omega of the slowest mode (2.3e6 rad/s): every mode decays as e^(-gamma t / 2)
  const double dt = 0.5 * m.stable_time_step();
  double peak_strain = 0.0, peak_pull = 0.0;
  auto pull_on_top = [&] {
    double pull = 0.0;
    for (index_t i : top.elements) pull += m.force(i).z();
    return pull;
  };
  int steps_after_break = -1;  // pull on until it breaks, stop the grip, relax 40 us
  for (int s = 0; s < static_cast<int>(200e-6 / dt) && steps_after_break < static_cast<int>(40e-6 / dt); ++s) {
    m.step(dt);
    peak_pull = std::max(peak_pull, std::abs(pull_on_top()));
    if (s % 50 == 0) peak_strain = std::max(peak_strain, m.energy().strain);
    if (steps_after_break >= 0) ++steps_after_break;
    if (steps_after_break < 0 && m.broken_count() > 0) {
      steps_after_break = 0;
      m.drive(top, Vec3::Zero());
    }
  }
  REQUIRE(m.broken_count() > 0);
  // The intact bonds leave the two ends in different pieces.
  BondGraph intact;
  for (std::size_t b = 0; b < d.bond_count(); ++b)
    if (m.intact(b)) {
      intact.first.push_back(d.bonds.first[b]), intact.second.push_back(d.bonds.second[b]);
      intact.length.push_back(d.bonds.length[b]);
    }
  intact.build_adjacency(d.count());
  const Components pieces = connected_components(intact, d.count());
  CHECK(pieces.id[bottom.elements.front()] != pieces.id[top.elements.front()]);
  // Relaxed: the pieces hold no strain and the pull on the driven end is gone.
  const double pull = pull_on_top();
  INFO(m.broken_count() << " bonds broken of " << d.bond_count() << "; peak pull " << peak_pull << " N");
  CHECK(m.energy().strain < 1e-6 * peak_strain);
  CHECK(std::abs(pull) < 1e-6 * peak_pull);
  // The broken bonds leave the electrical network: the bar is an open
  // circuit, found from the graph (R = +inf), and carries no current.
  const Domain cracked = without_broken_bonds(d, m);
  CHECK(cracked.bond_count() == d.bond_count() - m.broken_count());
  const TableSurfaces surfaces(terreros_table());
  ElectricalConditions ends;
  ends.potentials.push_back({"bottom", bottom.elements, 1.0});
  ends.potentials.push_back({"top", top.elements, 0.0});
  ElectricSettings cg;
  cg.solver.tolerance = 1e-12;
  const ElectricSolution whole = solve_electric(d, build_network(d, surfaces), ends, cg);
  const ElectricSolution open = solve_electric(cracked, build_network(cracked, surfaces), ends, cg);
  CHECK_FALSE(whole.open_circuit);
  CHECK(std::isfinite(whole.resistance));
  CHECK(open.open_circuit);
  CHECK(open.resistance == std::numeric_limits<double>::infinity());
  CHECK(std::abs(open.electrode_current[0]) < 1e-12 * std::abs(whole.electrode_current[0]));
  // Pulled slowly, it held up to its four columns' strength: 4 sigma_f pi r_mu^2
  // (measured -0.04 %; the margin is for the pull's dynamics and drag).
  const double r_mu = beam_stiffness(model, radius, radius, length).section_radius;
  CHECK(relative(peak_pull, 4 * model.strength * M_PI * r_mu * r_mu) < 1e-2);
}
