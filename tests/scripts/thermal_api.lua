-- The thermal API end to end on a 3 x 3 x 7 steel block (simple cubic,
-- spacing s: C = rho c s^3 per element, g = lambda s per bond), then the
-- errors a user can make.
local s = 1e-4
local steel = ohm.material{ name = "steel", density = 7900, resistivity = 0.73e-6, specific_heat = 500,
  conductivity = 15 }
local d = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {3 * s, 3 * s, 7 * s} }, spacing = s, material = steel }
local sim = ohm.scene{ domain = d, electric = { solver = "lu" }, thermal = { initial = 300 } }
sim:potential{ elements = d:face("zmin"), value = 0.01, name = "top" }
sim:potential{ elements = d:face("zmax"), value = 0.0, name = "bottom" }
assert(sim:temperature_at(0) == 300, "initial temperature")
local before = sim:thermal_state()
assert(math.abs(before.capacity / (d:count() * 7900 * 500 * s ^ 3) - 1) < 1e-12, "capacity")

-- Adiabatic: the heat stored is V I t.
local limit = 7900 * 500 * s * s / (6 * 15)  -- C / (6 g) for an element with 6 bonds
local r = sim:run{ duration = 10 * limit, progress = false }
assert(r.steps == 10 and math.abs(r.dt / limit - 1) < 1e-12, "explicit steps at the limit: " .. r.steps)
assert(r.electric_solves == 1 and r.mechanical_steps == 0, "models run")
local after = sim:thermal_state()
local I = sim:solve().current
assert(math.abs((after.stored_heat - before.stored_heat) / (0.01 * I * r.time) - 1) < 1e-10, "energy")
assert(after.max > after.min and after.min > 300, "heated")

-- Held faces and the steady state: the held elements stay at 300 K.
sim:temperature{ elements = d:face("zmin"), value = 300, name = "cold top" }
sim:temperature{ elements = d:face("zmax"), value = 300, name = "cold bottom" }
local st = sim:steady()
assert(st.residual < 1e-11, "steady residual")
assert(st.restarts == 0 and st.residual_floor > 0 and st.residual_floor < 1e-12,
  "steady: restarts " .. tostring(st.restarts) .. ", floor " .. tostring(st.residual_floor))
assert(sim:temperature_at(0) == 300, "held")
local peak = sim:thermal_state().max - 300
-- Middle layer of 6 bonds along z: (V/6)^2 (s / rho_e) per bond, parabola peak q N^2 / (8 g).
local q = (0.01 / 6) ^ 2 * s / 0.73e-6
assert(math.abs(peak / (q * 36 / (8 * 15 * s)) - 1) < 1e-9, "steady peak " .. peak)
ohm.save(sim, arg.dir .. "/thermal.h5")

-- A heat flux, implicit steps.
local flux = ohm.scene{ domain = d, thermal = { stepping = "implicit", solver = "cg", tolerance = 1e-13 } }
flux:heat_flux{ elements = d:face("zmax"), value = 0.2, name = "heater" }
local f = flux:run{ duration = 1e-3, dt = 1e-4, progress = false }
local fs = flux:thermal_state()
assert(f.steps == 10 and math.abs((fs.stored_heat - before.capacity * 293.15) / (0.2 * 1e-3) - 1) < 1e-8,
  "flux energy: " .. fs.stored_heat)

-- A time series: the start, every 3rd step and the last.
local series = ohm.scene{ domain = d, thermal = {} }
series:heat_flux{ elements = d:face("zmax"), value = 0.2 }
local ts = series:run{ duration = 7 * limit, output = arg.dir .. "/series.h5", every = 3, progress = false }
assert(ts.steps == 7 and ts.outputs == 4, "outputs: " .. ts.outputs)
local xmf = io.open(arg.dir .. "/series.xmf"):read("a")
assert(xmf:match('CollectionType="Temporal"') and xmf:match("series.h5:/steps/3/temperature"), "temporal XDMF")

-- Resistivity that follows temperature.
local warm = ohm.material{ name = "warm", density = 7900, resistivity = 0.73e-6, specific_heat = 500,
  conductivity = 15, resistivity_coefficient = 1e-3, reference_temperature = 293.15 }
assert(warm.resistivity_coefficient == 1e-3, "material key")
local wd = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {3 * s, 3 * s, 7 * s} }, spacing = s, material = warm }
local hot = ohm.scene{ domain = wd, electric = { solver = "lu" }, thermal = { initial = 393.15 } }
hot:potential{ elements = wd:face("zmin"), value = 0.01 }
hot:potential{ elements = wd:face("zmax"), value = 0.0 }
assert(math.abs(hot:solve().resistance / (6 * 0.73e-6 / (9 * s)) - 1.1) < 1e-12, "R at 393.15 K")

-- Errors name what is wrong.
local function fails(pattern, fn, ...)
  local ok, err = pcall(fn, ...)
  assert(not ok and err:match(pattern), "expected '" .. pattern .. "', got " .. tostring(err))
end
fails("exceeds the explicit step limit", sim.run, sim, { duration = 1, dt = 2 * limit, progress = false })
fails("implicit stepping needs dt", flux.run, flux, { duration = 1e-3 })
fails("give exactly one of duration = %(s%) and end_time = %(s%)", sim.run, sim, {})
fails("unknown key 'stepin' %(did you mean 'stepping'%?%)", ohm.scene, { domain = d, thermal = { stepin = "implicit" } })
fails("stepping must be \"explicit\" or \"implicit\"", ohm.scene, { domain = d, thermal = { stepping = "rk4" } })
fails("key 'eta' must be in %[0, 1%]", ohm.scene, { domain = d, thermal = { eta = 2 } })
fails("no thermal model", ohm.scene{ domain = d, electric = {} }.steady, ohm.scene{ domain = d, electric = {} })
fails("value must be a positive temperature", sim.temperature, sim, { elements = d:face("zmin"), value = -3 })
local bare = ohm.material{ name = "no heat data", resistivity = 1e-6 }
local d2 = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {2 * s, 2 * s, 2 * s} }, spacing = s, material = bare }
local cold = ohm.scene{ domain = d2, thermal = {} }
fails("material 'no heat data'.*conductivity", cold.run, cold, { duration = 1, progress = false })
fails("resistivity_coefficient needs reference_temperature", ohm.material, { name = "x", resistivity = 1e-6,
  resistivity_coefficient = 1e-3 })
fails("key 'every' must be", sim.run, sim, { duration = 1e-3, every = -1, progress = false })
print("thermal_api: all checks passed")
