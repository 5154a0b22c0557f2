-- Joule heating of the notched specimen against FEM (issue 6, validation c;
-- paper section 3.2).
--
-- Shows:  the cylinder r = 1 mm, l = 5 mm of AISI 304L minus a torus (major
--         1 mm, minor 0.5 mm) at mid-length, 1 V between its end faces,
--         adiabatic, 293.15 K, 0.5 ms of heating; the DEM result beside the
--         mesh-converged FEM reference of benchmarks/fem/notched_fem.py
--         (DOLFINx, axisymmetric, committed as CSV so no FEM is needed here).
-- Run:    ohmdem lua/cases/notched_joule.lua count=5000 seed=1
--         ohmdem lua/cases/notched_joule.lua count=10000 profile=1   (profiles along the axis)
--         ohmdem lua/cases/notched_joule.lua surfaces=voronoi        (Laguerre cells instead of the table)
--         ohmdem lua/cases/notched_joule.lua surfaces=voronoi electrodes=face   (potentials on the faces, as FEM)
-- Prints: R, the temperature at the centre (on the axis, in the notch plane) and the
--         maximum temperature, each beside FEM with the error (centre: the
--         mean over the elements within two mean radii of it); the number of
--         elements in the weakest section (a slice 4 mean radii thick at
--         mid-length, as the paper counts them); with profile=1 the
--         potential and temperature along the axis, binned, beside FEM.

local steel = ohm.material{ name = "AISI 304L", density = 7900, young = 210e9, poisson = 0.3,
  resistivity = 0.73e-6, specific_heat = 500, conductivity = 15 }
local radius, length = 1e-3, 5e-3
local shape = ohm.difference(ohm.cylinder{ radius = radius, length = length },
  ohm.torus{ center = {0, 0, length / 2}, major = radius, minor = 0.5e-3 })
local d = ohm.pack{ shape = shape, count = arg.count or 5000, material = steel, seed = arg.seed or 1 }

local surfaces = arg.surfaces or "table"   -- or "voronoi"
local sim = ohm.scene{ domain = d, electric = { tolerance = 1e-10, surfaces = surfaces },
                      thermal = { initial = 293.15, surfaces = surfaces } }
if arg.electrodes == "face" then  -- on the end faces, as the FEM model imposes them
  sim:potential{ face = "zmin", value = 1.0, name = "top" }
  sim:potential{ face = "zmax", value = 0.0, name = "bottom" }
else
  sim:potential{ elements = d:face("zmin"), value = 1.0, name = "top" }
  sim:potential{ elements = d:face("zmax"), value = 0.0, name = "bottom" }
end
local run = sim:run{ duration = arg.duration or 0.5e-3, dt = arg.dt, output = arg.output, every = arg.every }
local e = sim:solve()

-- The FEM reference: the last (finest) row of the committed CSV.
local folder = arg.fem or (arg[0]:match("^(.*)/lua/cases/") or ".") .. "/benchmarks/fem"
local function read_csv(path)
  local rows, header = {}, nil
  for line in assert(io.open(path), "cannot read " .. path):lines() do
    line = line:gsub("\r$", "")
    local fields = {}
    for x in line:gmatch("[^,]+") do fields[#fields + 1] = x end
    if not header then header = fields else
      local row = {}
      for k, name in ipairs(header) do row[name] = tonumber(fields[k]) end
      rows[#rows + 1] = row
    end
  end
  return rows
end
local fem = read_csv(folder .. "/notched_fem.csv")
fem = fem[#fem]

local mean_r = 0
for i = 0, d:count() - 1 do mean_r = mean_r + d:radius(i) / d:count() end
local centre_sum, centre_n, slice = 0, 0, 0
for i = 0, d:count() - 1 do
  local x, y, z = d:position(i)
  if math.abs(z - length / 2) < 2 * mean_r then slice = slice + 1 end
  if math.sqrt(x * x + y * y + (z - length / 2) ^ 2) < 2 * mean_r then
    centre_sum, centre_n = centre_sum + sim:temperature_at(i), centre_n + 1
  end
end
local centre = centre_sum / centre_n
local hottest = sim:thermal_state().max
local function err(ours, ref) return 100 * (ours / ref - 1) end
print(string.format("%d elements (mean radius %.1f um), %d in the weakest section (slice 4 r thick); %d steps of %.3e s",
  d:count(), 1e6 * mean_r, slice, run.steps, run.dt))
print(string.format("resistance          ours %.6e ohm  FEM %.6e ohm  error %+.2f %%", e.resistance,
  fem.resistance_ohm, err(e.resistance, fem.resistance_ohm)))
print(string.format("centre rise         ours %8.3f K      FEM %8.3f K      error %+.2f %% (%d elements averaged)",
  centre - 293.15, fem.centre_K - 293.15, err(centre - 293.15, fem.centre_K - 293.15), centre_n))
print(string.format("maximum rise        ours %8.3f K      FEM %8.3f K      error %+.2f %%", hottest - 293.15,
  fem.max_K - 293.15, err(hottest - 293.15, fem.max_K - 293.15)))

if arg.profile then
  local profile = read_csv(folder .. "/notched_fem_profiles.csv")
  local bins = 20
  local u, t, n = {}, {}, {}
  for j = 1, bins do u[j], t[j], n[j] = 0, 0, 0 end
  for i = 0, d:count() - 1 do
    local x, y, z = d:position(i)
    if x * x + y * y < (2 * mean_r) ^ 2 then
      local j = math.min(bins, math.floor(z / length * bins) + 1)
      u[j], t[j], n[j] = u[j] + sim:potential_at(i), t[j] + sim:temperature_at(i), n[j] + 1
    end
  end
  local function fem_at(z, key)  -- linear in the 101-point FEM profile
    local k = math.min(#profile - 1, math.floor(z / length * (#profile - 1)) + 1)
    local a, b = profile[k], profile[k + 1]
    return a[key] + (b[key] - a[key]) * (z - a.z_m) / (b.z_m - a.z_m)
  end
  print(string.format("%8s %6s %10s %10s %10s %10s", "z mm", "elems", "u ours V", "u FEM V", "T ours K", "T FEM K"))
  for j = 1, bins do
    local z = (j - 0.5) * length / bins
    if n[j] > 0 then
      print(string.format("%8.3f %6d %10.5f %10.5f %10.3f %10.3f", 1e3 * z, n[j], u[j] / n[j], fem_at(z, "potential_V"),
        t[j] / n[j], fem_at(z, "temperature_K")))
    end
  end
end
