-- Output that cannot be written, and good files that must survive a failed
-- write: every failure a Lua error naming the path, no good file replaced.
local s = 1e-4
local steel = ohm.material{ resistivity = 0.73e-6, density = 7900, specific_heat = 500, conductivity = 15 }
local d = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {3 * s, 3 * s, 7 * s} }, spacing = s, material = steel }
local sim = ohm.scene{ domain = d, electric = { solver = "lu" }, thermal = {} }
sim:potential{ elements = d:face("zmin"), value = 0.01, name = "top" }
sim:potential{ elements = d:face("zmax"), value = 0.0, name = "bottom" }
sim:solve()

local function fails(pattern, f, ...)
  local ok, err = pcall(f, ...)
  assert(not ok, "expected an error matching " .. pattern)
  assert(tostring(err):find(pattern, 1, true), "unexpected message: " .. tostring(err))
end
local function bytes(path)
  local f = assert(io.open(path, "rb"))
  local b = f:read("a")
  f:close()
  return b
end

-- A folder that does not exist, a path that is a folder.
fails("/nonexistent/out.h5", ohm.save, sim, "/nonexistent/out.h5")
fails(arg.dir, ohm.save, sim, arg.dir)
fails("/nonexistent/series.h5", sim.run, sim, { duration = 1e-3, output = "/nonexistent/series.h5", progress = false })
assert(math.abs(sim:thermal_state().mean - 293.15) < 1e-12 and sim:thermal_state().max == 293.15,
  "a run whose output cannot be opened must not step: " .. sim:thermal_state().max)

-- A good file stays as it was when a later run that would write it is
-- refused (dt above the explicit limit); a run that finishes replaces it
-- with a file that loads, even if the script fails right after.
local good = arg.dir .. "/good_state.h5"
ohm.save(sim, good)
local before = bytes(good)
fails("exceeds the explicit step limit", sim.run, sim, { duration = 1, dt = 1, output = good, progress = false })
assert(bytes(good) == before, "a refused run replaced the good file")
local heater = ohm.scene{ domain = d, thermal = {} }
heater:temperature{ elements = d:face("zmax"), value = 300, name = "cold" }
fails("no steady state", function()
  heater:heat_flux{ elements = d:face("zmin"), value = 1, name = "hot" }
  heater:run{ duration = 1e-2, output = good, progress = false }
  error("no steady state: the script fails after its run wrote")
end)
assert(ohm.load(good):count() == d:count(), "the file a finished run wrote loads")

-- ohm.load of files that are not ohmdem states.
local text = arg.dir .. "/not_hdf5.h5"
local f = assert(io.open(text, "w"))
f:write("this is not an HDF5 file\n")
f:close()
fails(text, ohm.load, text)
print("bad_outputs: all checks passed")
