-- Random packing of the paper's cylinder (r = 1 mm, l = 5 mm) by DEM compaction.
--
-- Shows:  ohm.pack on the validation cylinder of section 3.1, or on the
--         notched specimen (notched=1), with its quality figures.
-- Run:    ohmdem lua/cases/pack_cylinder.lua count=5000 seed=1 output=cyl5000.h5
--         ohmdem lua/cases/pack_cylinder.lua count=5000 notched=1
-- Prints: progress lines while compacting, then the domain report: interior
--         packing fraction, coordination histogram, overlaps, fabric
--         eigenvalues and elements outside the container.

local steel = ohm.material{ name = "AISI 304L", density = 7900, young = 210e9, poisson = 0.3,
  resistivity = 0.73e-6, specific_heat = 500, conductivity = 15 }
local shape = ohm.cylinder{ radius = 1e-3, length = 5e-3 }
if arg.notched == 1 then
  shape = ohm.difference(shape, ohm.torus{ center = {0, 0, 2.5e-3}, major = 1e-3, minor = 0.5e-3 })
end

local d = ohm.pack{ shape = shape, count = arg.count or 2000, material = steel, seed = arg.seed or 1 }
d:report()
print(string.format("mean radius %.1f um", 1e6 * (function()
  local s = 0
  for i = 0, d:count() - 1 do s = s + d:radius(i) end
  return s / d:count()
end)()))

if arg.output then
  ohm.save(d, arg.output)
  print("saved " .. arg.output)
end
