-- Regenerates the exported netlists of this folder and ngspice's output for
-- each (NAME.cir, NAME.raw; the .log is ngspice's console, not kept).
--
-- Run:    ./build/ohmdem netlists/make_netlists.lua      (from the repository root)
-- Shows:  ohm.export_spice / ohm.spice_check on small scenes: potentials,
--         imposed currents, EMFs, two materials.
-- Prints: one ngspice check line per netlist.
--
-- series_parallel.cir is drawn by hand; its output comes from
--   cd netlists && ngspice -b series_parallel.cir

local copper = ohm.material{ name = "copper", resistivity = 1.7e-8 }
local steel = ohm.material{ name = "AISI 304L", resistivity = 0.73e-6 }

local function write(name, sim)
  local c = ohm.spice_check(sim, { path = "netlists/" .. name .. ".cir", keep = true })
  os.remove("netlists/" .. name .. ".log")
  print(string.format("%-14s %s", name, c.summary))
  assert(c.passed, name .. ": ngspice disagrees with ohmdem")
end

local function between_faces(d, a, b)
  local sim = ohm.scene{ domain = d, electric = { tolerance = 1e-13 } }
  sim:potential{ elements = d:face(a), value = 1.0, name = "plus" }
  sim:potential{ elements = d:face(b), value = 0.0, name = "minus" }
  return sim
end

-- Two spheres of radius 50 um touching: one resistor.
local s = 1e-4
local two = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {2 * s, s, s} }, spacing = s, material = copper }
write("two_spheres", between_faces(two, "xmin", "xmax"))

-- 3 x 3 x 5 simple-cubic lattice between its end layers.
local cube = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {3 * s, 3 * s, 5 * s} }, spacing = s, material = copper }
write("lattice_3x3x5", between_faces(cube, "zmin", "zmax"))

-- A random packing of 200 elements with mixed conditions: both end faces
-- held, 50 A injected near the middle, and an EMF of 1 mV on three bonds.
local bar = ohm.cylinder{ radius = 1e-3, length = 5e-3 }
local packed = ohm.pack{ shape = bar, count = 200, material = steel, seed = 1, progress = false }
local mixed = between_faces(packed, "zmin", "zmax")
mixed:current{ elements = packed:select(function(x, y, z, r) return math.abs(z - 2.5e-3) < 4e-4 and x * x + y * y < 0.25e-6 end),
  value = 50, name = "injected" }
mixed:emf{ bonds = {0, 100, 200}, value = 1e-3 }
write("packing_200", mixed)

-- Two materials: the upper half of a 300-element packing is copper.
local both = ohm.pack{ shape = bar, count = 300, material = steel, seed = 2, progress = false }
both:set_material(both:select(function(x, y, z, r) return z > 2.5e-3 end), copper)
write("two_materials", between_faces(both, "zmin", "zmax"))
