-- Uniform-field cylinder: the first validation case of the paper (section 3.1).
--
-- Shows:  a cylinder r = 1 mm, l = 5 mm of AISI 304L, 1 V between its end
--         faces; the equivalent resistance of the DEM resistor network
--         against the analytic R = rho_e l / A (eq. 12 of the paper).
-- Run:    ohmdem                                  (this is the default case)
--         ohmdem lua/cases/cylinder_uniform.lua count=5000 seed=2 solver=cholesky
--         ohmdem lua/cases/cylinder_uniform.lua domain=lattice spacing=50e-6
--         (an FCC lattice needs a spacing whose layers, spacing / sqrt 2 apart, reach both ends)
--         ohmdem lua/cases/cylinder_uniform.lua output=cylinder.h5    (state for ParaView)
--         ohmdem lua/cases/cylinder_uniform.lua surfaces=voronoi      (Laguerre cells instead of the table)
--         ohmdem lua/cases/cylinder_uniform.lua surfaces=voronoi electrodes=face   (about 0.5 % at 2000 elements)
-- Prints: the domain report, the electrode sizes, the solver's iterations,
--         residual and time, and R_DEM beside R_th with the relative error.
--         The paper reports 6-10 % at 1000 elements, 4-6 % at 5000, 2.6-3 % at 20000.

local steel = ohm.material{ name = "AISI 304L", density = 7900, young = 210e9, poisson = 0.3,
  resistivity = 0.73e-6, specific_heat = 500, conductivity = 15 }
local radius, length = 1e-3, 5e-3
local bar = ohm.cylinder{ radius = radius, length = length }

local d
if (arg.domain or "pack") == "lattice" then
  d = ohm.lattice{ shape = bar, spacing = arg.spacing or 100e-6, arrangement = arg.arrangement or "cubic",
                   material = steel }
else
  d = ohm.pack{ shape = bar, count = arg.count or 1000, material = steel, seed = arg.seed or 1 }
end
d:report()

local sim = ohm.scene{ domain = d,
  electric = { solver = arg.solver, tolerance = 1e-10, surfaces = arg.surfaces or "table" } }
local top, bottom = d:face("zmin"), d:face("zmax")
if arg.electrodes == "face" then  -- the potentials on the end faces themselves
  sim:potential{ face = "zmin", value = 1.0, name = "top" }
  sim:potential{ face = "zmax", value = 0.0, name = "bottom" }
else                              -- held at the centres of the elements next to them (the paper's)
  sim:potential{ elements = top, value = 1.0, name = "top" }
  sim:potential{ elements = bottom, value = 0.0, name = "bottom" }
end
print(string.format("electrodes: zmin %d elements, zmax %d elements", #top, #bottom))

local r = sim:solve()
print("surfaces: " .. r.surfaces)
print(string.format("solver %s: %d iterations, residual %.2e, %.4f s", r.solver, r.iterations, r.residual, r.seconds))
local r_th = steel.resistivity * length / (math.pi * radius ^ 2)
print(string.format("analytic resistance rho_e l / A = %.6e ohm", r_th))
print(string.format("DEM resistance              R = %.6e ohm (error %+.2f %%)", r.resistance,
  100 * (r.resistance - r_th) / r_th))

if arg.output then
  ohm.save(sim, arg.output)
  print("saved " .. arg.output)
end
