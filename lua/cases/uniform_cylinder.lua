-- Uniform-field cylinder: the first validation case of the paper (section 3.1).
--
-- Shows:  a cylinder r = 1 mm, l = 5 mm of AISI 304L filled with a regular
--         lattice of equal touching spheres, its bonds and its electrode faces,
--         and the analytic resistance R = rho_e l / A that the network solve is
--         compared against.
-- Run:    ohmdem                                  (this is the default case)
--         ohmdem lua/cases/uniform_cylinder.lua spacing=50e-6 arrangement=fcc output=cyl.h5
-- Prints: element and bond counts, coordination, packing fraction, the
--         electrode faces, and R_th.

local spacing = arg.spacing or 100e-6           -- m, centre distance of neighbours
local arrangement = arg.arrangement or "cubic"  -- "cubic" or "fcc"

local steel = ohm.material{ name = "AISI 304L", density = 7900, young = 210e9, poisson = 0.3,
  resistivity = 0.73e-6, specific_heat = 500, conductivity = 15 }
local radius, length = 1e-3, 5e-3
local bar = ohm.cylinder{ radius = radius, length = length }

local d = ohm.lattice{ shape = bar, spacing = spacing, arrangement = arrangement, material = steel }
d:report()

local top, bottom = d:face("zmin"), d:face("zmax")
print(string.format("electrodes: zmin %d elements, zmax %d elements", #top, #bottom))

local r_th = steel.resistivity * length / (math.pi * radius ^ 2)
print(string.format("analytic resistance rho_e l / A = %.6e ohm", r_th))

if arg.output then
  ohm.save(d, arg.output)
  print("saved " .. arg.output)
end
