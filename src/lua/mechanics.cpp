// ohm.tension_test and ohm.calibrate_beams: the beam bonds' macro elastic
// constants and their calibration (dem/beam_calibration.h).
//   ohm.tension_test(d, {young = E_mu, radius_ratio =, poisson = 0.3, strain = 1e-4})
//     -> {young = E, poisson = nu, left_out = n}
//   ohm.calibrate_beams(d, {young = E, poisson = nu, micro_poisson = 0.3})
//     -> beams {young = E_mu, radius_ratio =, poisson = nu_mu},
//        reached {young =, poisson =, tension_tests =}
#include <cmath>

#include "dem/beam_calibration.h"
#include "lua/api.h"

namespace ohm::lua {

namespace {
BeamModel read_beams(TableReader& t) {
  BeamModel b;
  b.young = t.required_positive("young");
  b.radius_ratio = t.required_positive("radius_ratio");
  b.poisson = t.number("poisson", b.poisson);
  b.validate();
  return b;
}

// The calibration is kept with the domain (its figures go into state files).
void remember(Domain& d, const char* name, double value) {
  for (auto& [key, v] : d.figures)
    if (key == name) {
      v = value;
      return;
    }
  d.figures.emplace_back(name, value);
}
}  // namespace

int tension_test(lua_State* L) {
  const auto d = check_domain(L, 1, "ohm.tension_test: argument 1");
  TableReader t(L, 2, "ohm.tension_test");
  const BeamModel beams = read_beams(t);
  const double strain = t.positive("strain", 1e-4);
  t.finish();
  const ElasticModuli e = ohm::tension_test(*d, beams, strain);
  lua_createtable(L, 0, 3);
  set_number(L, "young", e.young);
  set_number(L, "poisson", e.poisson);
  set_integer(L, "left_out", static_cast<long long>(e.left_out));
  return 1;
}

int calibrate_beams(lua_State* L) {
  const auto d = check_domain(L, 1, "ohm.calibrate_beams: argument 1");
  TableReader t(L, 2, "ohm.calibrate_beams");
  ElasticModuli target;
  target.young = t.required_positive("young");
  target.poisson = t.required_number("poisson");
  const double micro_poisson = t.number("micro_poisson", BeamModel{}.poisson);
  t.finish();
  const BeamCalibration c = ohm::calibrate_beams(*d, target, micro_poisson);
  remember(*d, "beam_young", c.beams.young);
  remember(*d, "beam_radius_ratio", c.beams.radius_ratio);
  remember(*d, "beam_poisson", c.beams.poisson);
  // Two results: the beams (a table ohm.tension_test and scenes take) and
  // what their tension test gave.
  lua_createtable(L, 0, 3);
  set_number(L, "young", c.beams.young);
  set_number(L, "radius_ratio", c.beams.radius_ratio);
  set_number(L, "poisson", c.beams.poisson);
  lua_createtable(L, 0, 3);
  set_number(L, "young", c.reached.young);
  set_number(L, "poisson", c.reached.poisson);
  set_integer(L, "tension_tests", c.tension_tests);
  return 2;
}

}  // namespace ohm::lua
