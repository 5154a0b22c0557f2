-- One scene solved and heated on however many ranks mpirun starts: the
-- notched cylinder (cylinder r 1 mm, l 5 mm minus a torus) as an FCC
-- lattice, the half x > 0 of a second, ten times more resistive material;
-- 1 V across, Joule heating with explicit steps written as a time series,
-- then implicit steps and the steady state with one face held. The files it
-- writes must be the same whatever the rank count (tests/mpi/compare_ranks.cmake),
-- bit for bit: so its solves take "cg", whose iterates are the one-rank ones
-- on any number of ranks (the default, "ssor-cg", sweeps blocks that follow
-- the ranks and agrees with one rank to the tolerance).
local cg = { solver = "cg" }
local out = arg.out or "mpi_scene"
local steel = ohm.material{ name = "steel", density = 7900, resistivity = 0.73e-6, specific_heat = 500,
  conductivity = 15 }
local alloy = ohm.material{ name = "alloy", density = 7900, resistivity = 7.3e-6, specific_heat = 500,
  conductivity = 1.5 }
local shape = ohm.difference(ohm.cylinder{ radius = 1e-3, length = 5e-3 },
  ohm.torus{ center = {0, 0, 2.5e-3}, major = 1e-3, minor = 0.5e-3 })
local d = ohm.lattice{ shape = shape, spacing = 1.3e-4, arrangement = "fcc", material = steel }
d:set_material(d:select(function(x, y, z) return x > 0 end), alloy)
local sim = ohm.scene{ domain = d, electric = cg, thermal = cg }
sim:potential{ elements = d:face("zmin", {tolerance = 3}), value = 1.0, name = "top" }
sim:potential{ elements = d:face("zmax", {tolerance = 3}), value = 0.0, name = "bottom" }
local r = sim:solve()
print(string.format("ranks %d: %d elements, R = %.17g ohm", ohm.ranks, d:count(), r.resistance))
-- The default solver, ssor-cg, on these ranks: R within the tolerance of
-- cg's, each solved to 1e-10 (seen: 1e-10 apart on 2 and 3 ranks).
do
  local default = ohm.scene{ domain = d, electric = {} }
  default:potential{ elements = d:face("zmin", {tolerance = 3}), value = 1.0, name = "top" }
  default:potential{ elements = d:face("zmax", {tolerance = 3}), value = 0.0, name = "bottom" }
  local rd = default:solve()
  print(string.format("ranks %d: the default solver %s, R / R_cg - 1 = %.2e", ohm.ranks, rd.solver,
    rd.resistance / r.resistance - 1))
  assert(rd.solver == "ssor-cg" and math.abs(rd.resistance / r.resistance - 1) < 1e-9,
    "the default solver's R " .. rd.resistance .. " against cg's " .. r.resistance)
end
-- The network as a SPICE deck, gathered from the shares.
ohm.export_spice(sim, out .. "_deck.cir")
-- Values read back one at a time, wherever their rank: the same on every
-- rank count (compare_ranks.cmake compares these lines).
for k = 0, 6 do
  local i, b = (k * (d:count() - 1)) // 6, (k * (d:bond_count() - 1)) // 6
  print(string.format("probe %d: potential %.17g V, current %.17g A", k, sim:potential_at(i), sim:bond_current(b)))
end
local run = sim:run{ duration = 5e-3, output = out .. "_series.h5", every = 5, progress = false }
print(string.format("explicit: %d steps of %.6g s", run.steps, run.dt))
ohm.save(sim, out .. "_explicit.h5")
-- A checkpoint written from the shares, read back on every rank and run on
-- (the checkpoint itself holds the solve's wall time; the resumed run is compared).
sim:checkpoint(out .. "_checkpoint.h5")
local resumed = ohm.restart(out .. "_checkpoint.h5")
resumed:run{ duration = 2e-3, progress = false }
ohm.save(resumed, out .. "_resumed.h5")
-- Implicit steps and the steady state, one face held.
local cold = ohm.scene{ domain = d, electric = cg, thermal = { stepping = "implicit", solver = "cg" } }
cold:potential{ elements = d:face("zmin", {tolerance = 3}), value = 1.0, name = "top" }
cold:potential{ elements = d:face("zmax", {tolerance = 3}), value = 0.0, name = "bottom" }
cold:temperature{ elements = d:face("zmax", {tolerance = 3}), value = 293.15, name = "cold" }
cold:run{ duration = 5e-2, dt = 1e-2, progress = false }
ohm.save(cold, out .. "_implicit.h5")
cold:steady()
ohm.save(cold, out .. "_steady.h5")
-- A small bar heated by its current, without mechanics: 320 elements, two
-- reduction blocks, so on 3 ranks one rank's share holds no element (every
-- collective must still be taken by every rank).
local small = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {4e-4, 4e-4, 2e-3} }, spacing = 1e-4,
  arrangement = "cubic", material = steel }
local warm = ohm.scene{ domain = small, electric = cg, thermal = cg }
warm:potential{ face = "zmin", value = 1.0, name = "top" }
warm:potential{ face = "zmax", value = 0.0, name = "bottom" }
warm:run{ duration = 1e-3, progress = false }
ohm.save(warm, out .. "_small.h5")
-- A bonded bar pulled apart with the current on (contacts, Holm, Joule
-- heating, expansion): the loop runs on every rank, the solves across them.
-- 320 elements, two reduction blocks: on 3 ranks one rank owns no rows.
local bar = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {4e-4, 4e-4, 2e-3} }, spacing = 1e-4,
  arrangement = "cubic", material = ohm.material{ name = "steel", density = 7900, resistivity = 0.73e-6,
  specific_heat = 500, conductivity = 15, expansion = 17.3e-6 } }
local pulled = ohm.scene{ domain = bar, electric = { solver = "cg", contact_resistance = "holm" }, thermal = cg,
  mechanics = { young = 1.07e12, radius_ratio = 0.5, strength = 2e9, damping = 1e6 } }
pulled:potential{ elements = bar:face("zmin"), value = 1.0, name = "top" }
pulled:potential{ elements = bar:face("zmax"), value = 0.0, name = "bottom" }
pulled:fix{ elements = bar:face("zmin"), name = "base" }
pulled:velocity{ elements = bar:face("zmax"), value = {0, 0, 2}, name = "grip" }
pulled:sensor{ elements = bar:face("zmax"), name = "grip" }
local pull = pulled:run{ duration = 6e-6, output = out .. "_pulled.h5", every = 100, progress = false }
print(string.format("pulled: %d mechanical steps, %d bonds broken", pull.mechanical_steps,
  pulled:mechanics_state().broken_bonds))
print("mpi_scene: done")
