-- A notched bar pulled apart with a current through it (issue 9, point 5):
-- the coupled electro-thermo-mechanical loop.
--
-- Shows:  the notched cylinder of notched_joule.lua (r = 1 mm, l = 5 mm of
--         AISI 304L minus a torus of minor radius 0.5 mm at mid-length),
--         packed and bonded by beams calibrated to E = 210 GPa, nu = 0.3
--         (ohm.calibrate_beams, kept with the domain); zmin held, zmax
--         pulled along z at `speed`, 1 V between the end faces, Joule
--         heating and conduction, thermal expansion. A beam breaks when its
--         largest normal stress exceeds E_mu x `break_strain` (the stress of
--         a beam stretched by that strain); the electrical network is solved again,
--         warm-started, only when bonds break or lengths move beyond the
--         tolerance. The resistance rises as bonds break in the notch until
--         the circuit opens: the fragments are found from the graph and the
--         solve reports an open circuit (R = inf), not a failure. The pieces
--         push on each other through contacts, and while they touch they
--         conduct through Holm's constriction resistance.
-- Run:    ohmdem lua/cases/notched_tension.lua count=2000 seed=1 [speed=0.5] [break_strain=2e-3]
--                [duration=2.4e-5] [damping=2e6] [contact_resistance=holm|none] [solver=ssor-cg|cg]
--                [output=pull.h5]
-- Prints: the calibration, the run's plan, then every `rows` samples: time,
--         grip displacement, pull force, broken bonds, R / R0; at the end
--         the peak force, the displacement at which the circuit opened, and
--         the share of the run's time spent in electrical re-solves.

local steel = ohm.material{ name = "AISI 304L", density = 7900, young = 210e9, poisson = 0.3,
  resistivity = 0.73e-6, specific_heat = 500, conductivity = 15, expansion = 17.3e-6 }
local radius, length = 1e-3, 5e-3
local shape = ohm.difference(ohm.cylinder{ radius = radius, length = length },
  ohm.torus{ center = {0, 0, length / 2}, major = radius, minor = 0.5e-3 })
local d = ohm.pack{ shape = shape, count = arg.count or 2000, material = steel, seed = arg.seed or 1 }
local beams, reached = ohm.calibrate_beams(d, { young = 210e9, poisson = 0.3 })
print(string.format("%d elements, %d bonds; beams E_mu = %.4g Pa, radius ratio %.4f (E = %.1f GPa, nu = %.3f)",
  d:count(), d:bond_count(), beams.young, beams.radius_ratio, reached.young / 1e9, reached.poisson))

-- Fragments touch through contacts (on, as bonds can break) and conduct
-- through Holm's constriction resistance (contact_resistance=none: they do not).
local sim = ohm.scene{ domain = d, electric = { solver = arg.solver, tolerance = 1e-10,
    contact_resistance = arg.contact_resistance or "holm" },
  thermal = { initial = 293.15 },
  mechanics = { strength = beams.young * (arg.break_strain or 2e-3), damping = arg.damping or 2e6 } }  -- beams: the calibration
sim:potential{ elements = d:face("zmin"), value = 1.0, name = "top" }
sim:potential{ elements = d:face("zmax"), value = 0.0, name = "bottom" }
sim:fix{ elements = d:face("zmin"), name = "base" }
sim:velocity{ elements = d:face("zmax"), value = {0, 0, arg.speed or 0.5}, name = "grip" }
sim:sensor{ elements = d:face("zmax"), name = "grip" }
local R0 = sim:solve().resistance

local run = sim:run{ duration = arg.duration or 2.4e-5, output = arg.output, every = arg.every or 500,
  record_every = arg.record_every or 20 }
local rec = run.record
local grip = rec.sensors.grip
local peak, opened, reclosed = 0, nil, 0
print(string.format("%12s %12s %12s %8s %10s", "t (s)", "u (m)", "pull (N)", "broken", "R / R0"))
local every = math.max(1, math.floor(#rec.time / (arg.rows or 24)))
for k = 1, #rec.time do
  peak = math.max(peak, grip.reaction[k][3])
  if not opened and rec.resistance[k] == math.huge then opened = grip.displacement[k][3] end
  if opened and rec.resistance[k] < math.huge then reclosed = reclosed + 1 end
  if k % every == 0 or k == #rec.time then
    print(string.format("%12.4e %12.4e %12.4e %8d %10.6f", rec.time[k], grip.displacement[k][3],
      grip.reaction[k][3], rec.broken_bonds[k], rec.resistance[k] / R0))
  end
end
print(string.format("peak pull %.4g N (nominal stress on the notch section %.4g MPa); circuit %s",
  peak, peak / (math.pi * 0.5e-3 ^ 2) / 1e6,
  opened and string.format("open from u = %.4e m", opened) or "still closed"))
if reclosed > 0 then print(string.format("the pieces touched and conducted again in %d samples after it opened", reclosed)) end
print(string.format("%d mechanical steps, %d thermal steps, %d electrical solves; time: mechanics %.2f s, " ..
  "electric %.2f s (%.1f %%), thermal %.2f s, whole run %.2f s", run.mechanical_steps, run.steps, run.electric_solves,
  run.mechanical_seconds, run.electric_seconds, 100 * run.electric_seconds / run.seconds, run.thermal_seconds,
  run.seconds))
print(string.format("hottest element %.3f K", sim:thermal_state().max))
