-- Calibration of the cohesive beam bonds (André et al. 2012) on a bonded
-- cylinder (r = 1 mm, l = 5 mm), for AISI 304L: macro E = 210 GPa, nu = 0.3.
--
-- Shows:  ohm.tension_test (quasi-static uniaxial tension along z at small
--         strain, solved as linear statics: ends held axially and free to
--         slide, E from the reaction on zmax, nu from the radial contraction
--         of the middle half) and ohm.calibrate_beams (radius ratio from nu,
--         then E_mu from E). The result is kept with the domain:
--         d:report() lists it and ohm.save writes it.
-- Run:    ohmdem lua/cases/calibrate_beams.lua count=2000 seed=1 [sweep=1] [output=beams.h5]
-- Prints: with sweep=1, macro E / E_mu and nu for radius ratios 0.05 .. 1.5;
--         then the calibrated E_mu, radius ratio and the E, nu they give.

local steel = ohm.material{ name = "AISI 304L", density = 7900, young = 210e9, poisson = 0.3 }
local d = ohm.pack{ shape = ohm.cylinder{ radius = 1e-3, length = 5e-3 }, count = arg.count or 2000,
  material = steel, seed = arg.seed or 1 }
print(string.format("%d elements, %d bonds, coordination %.3f", d:count(), d:bond_count(), d:coordination()))

if arg.sweep == 1 then
  print(string.format("%12s %12s %10s", "radius_ratio", "E / E_mu", "nu"))
  for _, ratio in ipairs{ 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.5 } do
    local e = ohm.tension_test(d, { young = 1e12, radius_ratio = ratio })
    print(string.format("%12.2f %12.5f %10.5f", ratio, e.young / 1e12, e.poisson))
  end
end

local t0 = os.clock()
local beams, reached = ohm.calibrate_beams(d, { young = 210e9, poisson = 0.3 })
print(string.format("calibrated beams: E_mu = %.4g Pa, radius ratio = %.5f, nu_mu = %.2f (%d tension tests, %.1f s cpu)",
  beams.young, beams.radius_ratio, beams.poisson, reached.tension_tests, os.clock() - t0))
local check = ohm.tension_test(d, beams)
print(string.format("tension test with them: E = %.2f GPa (target 210), nu = %.4f (target 0.3)",
  check.young / 1e9, check.poisson))
if arg.output then
  ohm.save(d, arg.output)
  print("saved " .. arg.output)
end
