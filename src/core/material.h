#pragma once
// A material: the bulk properties the physics models read (SI units).
// A property that a scene does not give is NaN ("not set"); a model that needs
// it asks for it through require(), which names the material and the property.
#include <limits>
#include <string>

namespace ohm {

struct Material {
  static constexpr double unset = std::numeric_limits<double>::quiet_NaN();

  std::string name = "material";
  double density = unset;        // kg/m^3
  double young = unset;          // Pa
  double poisson = unset;        // -
  double resistivity = unset;    // ohm m
  double specific_heat = unset;  // J/(kg K)
  double conductivity = unset;   // W/(m K), thermal
  // rho_e(theta) = resistivity (1 + beta (theta - theta_0)) when both are set.
  double resistivity_coefficient = unset;  // beta, 1/K (any sign)
  double reference_temperature = unset;    // theta_0, K
  // Linear thermal expansion, 1/K (any sign): a bonded scene's beams take
  // the rest length L0 (1 + alpha (theta - theta_initial)) (scene/mechanics_model.h).
  double expansion = unset;

  // Throws InputError naming the property if any set value is out of range
  // (non-finite, non-positive, or Poisson's ratio outside (-1, 0.5); the
  // resistivity coefficient may be of any sign, and needs the reference
  // temperature beside it).
  void validate() const;
  // The resistivity at temperature theta (K): rho_e(theta) if the material
  // has a coefficient, else the resistivity. Throws InputError if it is not
  // positive there.
  double resistivity_at(double theta) const;
  bool temperature_dependent() const { return resistivity_coefficient == resistivity_coefficient; }
  // The value of a property a model needs; throws if it is not set.
  double require(double Material::*property, const char* property_name,
                 const char* needed_by) const;
};

// The properties by their script and file names, in DESIGN 2.2 order: the
// Lua binding and the state files both walk this one table.
struct MaterialProperty {
  const char* key;
  double Material::*member;
};
inline constexpr MaterialProperty material_properties[] = {
    {"density", &Material::density},
    {"young", &Material::young},
    {"poisson", &Material::poisson},
    {"resistivity", &Material::resistivity},
    {"specific_heat", &Material::specific_heat},
    {"conductivity", &Material::conductivity},
    {"resistivity_coefficient", &Material::resistivity_coefficient},
    {"reference_temperature", &Material::reference_temperature},
    {"expansion", &Material::expansion},
};

}  // namespace ohm
