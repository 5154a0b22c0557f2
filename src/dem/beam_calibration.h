#pragma once
// Macro elastic constants of a beam-bonded domain, and the calibration of
// the beams to a target (André et al. 2012): at a fixed radius ratio the
// macro E is proportional to E_mu (K is), and the macro nu does not depend
// on E_mu at all, so the ratio is found first from nu alone (regula falsi) and
// E_mu then follows in one step.
#include "core/domain.h"
#include "dem/beam_bond.h"

namespace ohm {

struct ElasticModuli {
  double young = 0.0;    // Pa
  double poisson = 0.0;  // -
  std::size_t left_out = 0;  // elements outside the largest bonded piece (held, not measured)
};

// Quasi-static uniaxial tension along z at small strain (linear statics,
// dem/beam_statics.h): the elements of face zmin held at u_z = 0, those of
// zmax at u_z = strain * h, h the distance between the two sets' mean
// centre planes; both ends free to slide sideways (uniaxial stress), one
// zmin element pinned in x and y and a second in y so that no rigid motion
// is left. E = (F / A) / strain with F the reaction on zmax and A = container
// volume / container height (a prism along z); nu = -eps_r / strain, eps_r
// the least-squares fit u_r = eps_r r over the elements of the middle half.
// Elements outside the largest bonded piece (rattlers) are held and counted.
ElasticModuli tension_test(const Domain& d, const BeamModel& beams, double strain = 1e-4);

struct BeamCalibration {
  BeamModel beams;        // E_mu, radius ratio, nu_mu
  ElasticModuli reached;  // the tension test of the calibrated beams
  int tension_tests = 0;  // how many the search took
};

// Finds the radius ratio in [0.05, 1.5] whose tension test gives the target
// nu (to 1e-5), then E_mu for the target E (exact: E is linear in E_mu). Throws InputError naming the
// range of nu the domain can reach if the target is outside it.
BeamCalibration calibrate_beams(const Domain& d, const ElasticModuli& target, double micro_poisson = 0.3);

}  // namespace ohm
