-- Adiabatic Joule heating of the uniform cylinder (issue 6, validation a).
--
-- Shows:  an electric + thermal scene: the cylinder r = 1 mm, l = 5 mm of
--         AISI 304L, 1 V between its end faces, no heat leaving it; the time
--         loop steps the heat conduction with the Joule power as source.
-- Run:    ohmdem lua/cases/joule_adiabatic.lua count=1000 duration=1e-3
--         ohmdem lua/cases/joule_adiabatic.lua stepping=implicit dt=2e-4
--         ohmdem lua/cases/joule_adiabatic.lua domain=lattice spacing=100e-6
-- Prints: the run's plan, then ours beside the continuum: the mean
--         temperature rise (weighted by heat capacity) against
--         (V/l)^2 / (rho_e rho_c c) t (13.9 K per ms), and the heat put in
--         against V^2 / R_th t, with the relative errors; and the check that
--         the heat stored equals V I t of the DEM network.

local steel = ohm.material{ name = "AISI 304L", density = 7900, young = 210e9, poisson = 0.3,
  resistivity = 0.73e-6, specific_heat = 500, conductivity = 15 }
local radius, length, volts = 1e-3, 5e-3, 1.0
local bar = ohm.cylinder{ radius = radius, length = length }
local d
if (arg.domain or "pack") == "lattice" then
  d = ohm.lattice{ shape = bar, spacing = arg.spacing or 100e-6, material = steel }
else
  d = ohm.pack{ shape = bar, count = arg.count or 1000, material = steel, seed = arg.seed or 1 }
end

local sim = ohm.scene{ domain = d, electric = { tolerance = 1e-12 },
  thermal = { initial = 293.15, stepping = arg.stepping or "explicit" } }
sim:potential{ elements = d:face("zmin"), value = volts, name = "top" }
sim:potential{ elements = d:face("zmax"), value = 0.0, name = "bottom" }
local start = sim:thermal_state()
local run = sim:run{ duration = arg.duration or 1e-3, dt = arg.dt }
local t = sim:thermal_state()
local e = sim:solve()   -- the same network again: R and I for the check below

local rate = (volts / length) ^ 2 / (steel.resistivity * steel.density * steel.specific_heat)
local r_th = steel.resistivity * length / (math.pi * radius ^ 2)
local rise, heat = t.mean - start.mean, t.stored_heat - start.stored_heat
print(string.format("%d elements, %d steps of %.3e s (explicit limit %.3e s), %.3f s", d:count(), run.steps,
  run.dt, run.step_limit, run.seconds))
print(string.format("mean temperature rise  ours %.4f K   continuum %.4f K (%.3f K/ms)   error %+.2f %%", rise,
  rate * t.time, 1e-3 * rate, 100 * (rise / (rate * t.time) - 1)))
print(string.format("heat put in            ours %.6e J  continuum %.6e J   error %+.2f %%", heat,
  volts ^ 2 / r_th * t.time, 100 * (heat / (volts ^ 2 / r_th * t.time) - 1)))
print(string.format("heat stored / (V I t) of the DEM network - 1 = %.2e", heat / (volts * e.current * t.time) - 1))
print(string.format("capacity: sum C_i %.6e J/K, continuum rho c V %.6e J/K", t.capacity,
  steel.density * steel.specific_heat * math.pi * radius ^ 2 * length))
