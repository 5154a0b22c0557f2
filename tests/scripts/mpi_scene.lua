-- One scene solved and heated on however many ranks mpirun starts: the
-- notched cylinder (cylinder r 1 mm, l 5 mm minus a torus) as an FCC
-- lattice, the half x > 0 of a second, ten times more resistive material;
-- 1 V across, Joule heating with explicit steps written as a time series,
-- then implicit steps and the steady state with one face held. The files it
-- writes must be the same whatever the rank count (tests/mpi/compare_ranks.cmake).
local out = arg.out or "mpi_scene"
local steel = ohm.material{ name = "steel", density = 7900, resistivity = 0.73e-6, specific_heat = 500,
  conductivity = 15 }
local alloy = ohm.material{ name = "alloy", density = 7900, resistivity = 7.3e-6, specific_heat = 500,
  conductivity = 1.5 }
local shape = ohm.difference(ohm.cylinder{ radius = 1e-3, length = 5e-3 },
  ohm.torus{ center = {0, 0, 2.5e-3}, major = 1e-3, minor = 0.5e-3 })
local d = ohm.lattice{ shape = shape, spacing = 1.3e-4, arrangement = "fcc", material = steel }
d:set_material(d:select(function(x, y, z) return x > 0 end), alloy)
local sim = ohm.scene{ domain = d, electric = {}, thermal = {} }
sim:potential{ elements = d:face("zmin", {tolerance = 3}), value = 1.0, name = "top" }
sim:potential{ elements = d:face("zmax", {tolerance = 3}), value = 0.0, name = "bottom" }
local r = sim:solve()
print(string.format("ranks %d: %d elements, R = %.17g ohm", ohm.ranks, d:count(), r.resistance))
local run = sim:run{ duration = 5e-3, output = out .. "_series.h5", every = 5, progress = false }
print(string.format("explicit: %d steps of %.6g s", run.steps, run.dt))
ohm.save(sim, out .. "_explicit.h5")
-- Implicit steps and the steady state, one face held.
local cold = ohm.scene{ domain = d, electric = {}, thermal = { stepping = "implicit" } }
cold:potential{ elements = d:face("zmin", {tolerance = 3}), value = 1.0, name = "top" }
cold:potential{ elements = d:face("zmax", {tolerance = 3}), value = 0.0, name = "bottom" }
cold:temperature{ elements = d:face("zmax", {tolerance = 3}), value = 293.15, name = "cold" }
cold:run{ duration = 5e-2, dt = 1e-2, progress = false }
ohm.save(cold, out .. "_implicit.h5")
cold:steady()
ohm.save(cold, out .. "_steady.h5")
print("mpi_scene: done")
