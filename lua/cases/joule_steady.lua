-- Steady Joule heating with both end faces held at 293.15 K (issue 6,
-- validation b).
--
-- Shows:  sim:temperature on element sets and the thermal steady state
--         sim:steady(): the cylinder r = 1 mm, l = 5 mm of AISI 304L, a small
--         voltage between its end faces, heat leaving only through them.
-- Run:    ohmdem lua/cases/joule_steady.lua count=2000 volts=0.05
--         ohmdem lua/cases/joule_steady.lua domain=lattice spacing=100e-6
-- Prints: the temperature rise in ten slices along the axis (mean over the
--         slice's elements) beside the continuum parabola
--         theta(z) = theta_0 + (V/l)^2 z (l - z) / (2 rho_e lambda) averaged
--         over the same slice, and the error on the peak.

local steel = ohm.material{ name = "AISI 304L", density = 7900, young = 210e9, poisson = 0.3,
  resistivity = 0.73e-6, specific_heat = 500, conductivity = 15 }
local radius, length, volts = 1e-3, 5e-3, arg.volts or 0.05
local bar = ohm.cylinder{ radius = radius, length = length }
local d
if (arg.domain or "pack") == "lattice" then
  d = ohm.lattice{ shape = bar, spacing = arg.spacing or 100e-6, material = steel }
else
  d = ohm.pack{ shape = bar, count = arg.count or 2000, material = steel, seed = arg.seed or 1 }
end

local sim = ohm.scene{ domain = d, electric = { tolerance = 1e-12 }, thermal = { initial = 293.15 } }
local top, bottom = d:face("zmin"), d:face("zmax")
sim:potential{ elements = top, value = volts, name = "top" }
sim:potential{ elements = bottom, value = 0.0, name = "bottom" }
sim:temperature{ elements = top, value = 293.15, name = "top" }
sim:temperature{ elements = bottom, value = 293.15, name = "bottom" }
local s = sim:steady()
print(string.format("%d elements; steady state: %d CG iterations, residual %.1e, %.3f s", d:count(), s.iterations,
  s.residual, s.seconds))

local k = (volts / length) ^ 2 / (2 * steel.resistivity * steel.conductivity)
local function theta(z) return k * z * (length - z) end
local function mean_theta(a, b)  -- the parabola's mean over [a, b]
  local F = function(z) return k * (length * z * z / 2 - z ^ 3 / 3) end
  return (F(b) - F(a)) / (b - a)
end
local slices = 10
local sum, count = {}, {}
for j = 1, slices do sum[j], count[j] = 0, 0 end
for i = 0, d:count() - 1 do
  local _, _, z = d:position(i)
  local j = math.min(slices, math.max(1, math.floor(z / length * slices) + 1))
  sum[j] = sum[j] + sim:temperature_at(i) - 293.15
  count[j] = count[j] + 1
end
print(string.format("%10s %10s %12s %12s %8s", "z mm", "elements", "ours K", "continuum K", "error"))
for j = 1, slices do
  local a, b = (j - 1) * length / slices, j * length / slices
  local ours, exact = sum[j] / count[j], mean_theta(a, b)
  print(string.format("%10.2f %10d %12.5f %12.5f %+7.2f%%", 1e3 * (a + b) / 2, count[j], ours, exact,
    100 * (ours / exact - 1)))
end
local peak = sim:thermal_state().max - 293.15
print(string.format("peak rise: ours %.5f K, continuum %.5f K (error %+.2f %%)", peak, theta(length / 2),
  100 * (peak / theta(length / 2) - 1)))
