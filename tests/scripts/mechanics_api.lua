-- The mechanics of a scene from Lua, end to end on a 4 x 4 x 20 simple-cubic
-- steel bar (spacing s: each beam E_mu pi r_mu^2 / s per unit strain), then
-- the errors a user can make.
local s = 1e-4
local steel = ohm.material{ name = "steel", density = 7900, resistivity = 0.73e-6, specific_heat = 500,
  conductivity = 15, expansion = 17.3e-6 }
local d = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {4 * s, 4 * s, 20 * s} }, spacing = s,
  arrangement = "cubic", material = steel }
local function refused(pattern, f, ...)
  local ok, message = pcall(f, ...)
  assert(not ok, "expected an error matching '" .. pattern .. "'")
  assert(tostring(message):find(pattern), "wrong message: " .. tostring(message))
end
local beams = { young = 1.07e12, radius_ratio = 0.5 }

-- Settings and their errors.
refused("give young = .* or calibrate them", ohm.scene, { domain = d, mechanics = {} })
refused("unknown key 'strenght'", ohm.scene, { domain = d, mechanics = { young = 1e12, radius_ratio = 0.5, strenght = 1 } })
refused("radius_ratio' must be positive", ohm.scene, { domain = d, mechanics = { young = 1e12, radius_ratio = -1 } })
refused("mechanics with surfaces = \"voronoi\" is not available", ohm.scene,
  { domain = d, electric = { surfaces = "voronoi" }, thermal = { surfaces = "voronoi" }, mechanics = beams })
refused("contact_resistance = \"holm\" needs mechanics with contacts", ohm.scene,
  { domain = d, electric = { contact_resistance = "holm" }, mechanics = beams })
refused("contact_resistance' must be \"none\" or \"holm\"", ohm.scene,
  { domain = d, electric = { contact_resistance = "ohm" }, mechanics = beams })
local dry = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {2 * s, 2 * s, 2 * s} }, spacing = s,
  material = ohm.material{ name = "no density", resistivity = 1e-6 } }
refused("material 'no density' has no density", ohm.scene, { domain = dry, mechanics = beams })

-- A bar pulled with a current through it; the beams break at 2e-3 of strain.
local sim = ohm.scene{ domain = d, electric = { contact_resistance = "holm" }, mechanics = { young = beams.young,
  radius_ratio = 0.5, strength = 2e-3 * beams.young, damping = 1e6 } }
assert(sim:mechanics_state().contacts, "contacts on by default when bonds can break")
assert(tostring(sim):find("mechanics on"), tostring(sim))
sim:potential{ elements = d:face("zmin"), value = 1, name = "bottom" }
sim:potential{ elements = d:face("zmax"), value = 0, name = "top" }
sim:fix{ elements = d:face("zmin"), name = "base" }
refused("already has an imposed velocity", sim.force, sim, { elements = d:face("zmin"), value = {0, 0, 1} })
refused("value' must be a table of three finite numbers", sim.velocity, sim, { elements = d:face("zmax"), value = {0, 1} })
refused("unknown key 'valeu'", sim.velocity, sim, { elements = d:face("zmax"), value = {0, 0, 1}, valeu = 1 })
refused("missing key 'value'", sim.velocity, sim, { elements = d:face("zmax") })
sim:velocity{ elements = d:face("zmax"), value = {0, 0, 1}, name = "grip" }
sim:sensor{ elements = d:face("zmax"), name = "grip" }
sim:sensor{ elements = d:face("zmin"), name = "base" }
refused("a sensor named 'grip' exists already", sim.sensor, sim, { elements = d:face("zmin"), name = "grip" })
refused("record_every = needs a scene with mechanics", ohm.scene{ domain = d, thermal = {} }.run,
  ohm.scene{ domain = d, thermal = {} }, { duration = 1e-3, record_every = 2 })
refused("exceeds the beam network's stable step", sim.run, sim, { duration = 1e-6, dt = 1e-6 })

local R0 = sim:solve().resistance
local state = sim:mechanics_state()
assert(state.broken_bonds == 0 and state.intact_bonds == d:bond_count(), "intact at rest")
-- Half the breaking strain first: R grows with the lengths, nothing breaks.
local L = 19 * s
local half = sim:run{ duration = 1e-3 * L / 1, progress = false, record_every = 10 }
assert(half.mechanical_steps > 0 and half.steps == 0, "mechanical steps only")
local rec = half.record
assert(#rec.time == #rec.broken_bonds and #rec.time == #rec.sensors.grip.reaction, "record columns")
assert(rec.broken_bonds[#rec.time] == 0, "nothing broken at half the strain")
local u = sim:sensor_reading("grip").displacement[3]
assert(math.abs(u / 1e-3 / L - 1) < 1e-9, "grip displacement " .. u)
assert(sim:sensor_reading("grip").reaction[3] > 0 and sim:sensor_reading("base").reaction[3] < 0, "tension")
local R = sim:solve().resistance
assert(R > R0 and R < R0 * (1 + 2e-3), "R follows the stretch: " .. R / R0)
-- On to the break: the circuit opens, and the run says so in its record.
local pull = sim:run{ duration = 3e-3 * L / 1, progress = false }
local last = #pull.record.time
assert(pull.record.broken_bonds[last] > 0, "broken")
assert(pull.record.resistance[last] == math.huge, "open circuit: " .. pull.record.resistance[last])
local e = sim:solve()
assert(e.open_circuit and e.resistance == math.huge, "solve: open circuit")
assert(pull.electric_solves < pull.mechanical_steps, "re-solved only when the network changed")
-- The script's domain is the rest state, untouched.
local x, y, z = d:position(d:count() - 1)
assert(z < 20 * s, "the script's domain did not move")
ohm.save(sim, (arg.dir or ".") .. "/mechanics_api.h5")
assert(ohm.load((arg.dir or ".") .. "/mechanics_api.h5"):count() == d:count(), "saved state loads")

-- Thermal expansion: a held-ended chain heated by 50 K pushes on its
-- supports with E_mu A alpha dT. (A thicker bar reads a little less: its
-- free layers widen, its held end layers do not, and the beams between tilt.)
local chain = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {s, s, 20 * s} }, spacing = s,
  arrangement = "cubic", material = steel }
local hot = ohm.scene{ domain = chain, thermal = { initial = 293.15 }, mechanics = { young = beams.young, radius_ratio = 0.5,
  damping = 3e7 } }
hot:fix{ elements = chain:face("zmin"), name = "base" }
hot:fix{ elements = chain:face("zmax"), name = "top" }
hot:sensor{ elements = chain:face("zmax"), name = "top" }
hot:temperature{ elements = chain:select(function() return true end), value = 343.15, name = "everywhere" }
local r = hot:run{ duration = 1e-5, progress = false }
local EA = beams.young * math.pi * (0.5 * s / 2) ^ 2
local expected = -EA * 17.3e-6 * 50
local got = hot:sensor_reading("top").reaction[3]
assert(math.abs(got / expected - 1) < 1e-9, "thermal reaction " .. got .. " against " .. expected)
-- A checkpoint of a bonded, heated, breaking scene continues bit for bit.
local function pulled()
  local p = ohm.scene{ domain = d, electric = { contact_resistance = "holm" }, thermal = {},
    mechanics = { young = beams.young, radius_ratio = 0.5, strength = 2e-3 * beams.young, damping = 1e6 } }
  p:potential{ elements = d:face("zmin"), value = 1, name = "bottom" }
  p:potential{ elements = d:face("zmax"), value = 0, name = "top" }
  p:fix{ elements = d:face("zmin"), name = "base" }
  p:velocity{ elements = d:face("zmax"), value = {0, 0, 2}, name = "grip" }
  p:sensor{ elements = d:face("zmax"), name = "grip" }
  return p
end
local step = pulled():mechanics_state().stable_step
local a = pulled()
a:run{ duration = 1500 * step, dt = step, progress = false }
local b = pulled()
b:run{ duration = 700 * step, dt = step, progress = false }
local checkpoint = (arg.dir or ".") .. "/mechanics_checkpoint.h5"
b:checkpoint(checkpoint)
local c = ohm.restart(checkpoint)
c:run{ duration = 800 * step, dt = step, progress = false }
assert(a:mechanics_state().broken_bonds > 0, "it broke")
for _, key in ipairs({ "broken_bonds", "kinetic_energy", "strain_energy", "time" }) do
  assert(c:mechanics_state()[key] == a:mechanics_state()[key], "restart: " .. key)
end
assert(c:sensor_reading("grip").reaction[3] == a:sensor_reading("grip").reaction[3], "restart: reaction")
assert(c:thermal_state().max == a:thermal_state().max, "restart: temperatures")

print(string.format("mechanics_api: R x %.6f at half the breaking strain, open after %d broken bonds, " ..
  "thermal reaction %.6g N; all checks passed", R / R0, pull.record.broken_bonds[last], got))
