#include "core/material.h"

#include <cmath>

#include "core/error.h"

namespace ohm {

namespace {
void check_positive(const Material& m, double value, const char* property) {
  if (std::isnan(value)) return;  // not set
  if (!std::isfinite(value) || value <= 0.0)
    throw InputError("material '" + m.name + "': " + property +
                     " must be positive and finite, got " + std::to_string(value));
}
}  // namespace

void Material::validate() const {
  check_positive(*this, density, "density");
  check_positive(*this, young, "young");
  check_positive(*this, resistivity, "resistivity");
  check_positive(*this, specific_heat, "specific_heat");
  check_positive(*this, conductivity, "conductivity");
  check_positive(*this, reference_temperature, "reference_temperature");
  if (!std::isnan(resistivity_coefficient)) {
    if (!std::isfinite(resistivity_coefficient))
      throw InputError("material '" + name + "': resistivity_coefficient must be finite");
    if (std::isnan(reference_temperature))
      throw InputError("material '" + name + "': resistivity_coefficient needs reference_temperature (theta_0, K)");
  }
  if (!std::isnan(expansion) && !std::isfinite(expansion))
    throw InputError("material '" + name + "': expansion must be finite");
  if (!std::isnan(poisson) && !(poisson > -1.0 && poisson < 0.5))
    throw InputError("material '" + name + "': poisson must lie in (-1, 0.5), got " +
                     std::to_string(poisson));
}

double Material::resistivity_at(double theta) const {
  if (!temperature_dependent()) return resistivity;
  const double r = resistivity * (1.0 + resistivity_coefficient * (theta - reference_temperature));
  if (!(r > 0))
    throw InputError("material '" + name + "': the resistivity is not positive at " + std::to_string(theta) +
                     " K (rho_0 (1 + beta (theta - theta_0)) = " + std::to_string(r) + ")");
  return r;
}

double Material::require(double Material::*property, const char* property_name,
                         const char* needed_by) const {
  const double value = this->*property;
  if (std::isnan(value))
    throw InputError("material '" + name + "' has no " + property_name + ", which " +
                     needed_by + " needs");
  return value;
}

}  // namespace ohm
