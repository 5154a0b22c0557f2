-- sim:checkpoint and ohm.restart continue a run with the same bits as a run
-- that never stopped. The scene exercises everything a continuation depends
-- on: a resistivity that follows the temperature (the network is solved
-- again, warm-started from the last potentials, whenever it moved by more
-- than resolve_tolerance), Joule heating, a held face, a heat flux, custom
-- surface rows; explicit and implicit stepping.
local s = 1e-4
local steel = ohm.material{ name = "steel", density = 7900, resistivity = 0.73e-6, specific_heat = 500,
  conductivity = 15, resistivity_coefficient = 4e-3, reference_temperature = 293.15 }
local d = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {4 * s, 3 * s, 9 * s} }, spacing = s, material = steel }
local rows = { {n = 4, alpha = 3.5, fv = 0.5}, {n = 6, alpha = 4, fv = 0.5236} }

local function build(stepping)
  local sim = ohm.scene{ domain = d,
    electric = { solver = "cg", tolerance = 1e-12, resolve_tolerance = 1e-3, surfaces = rows },
    thermal = { stepping = stepping, solver = "cg", tolerance = 1e-13, eta = 0.9 } }
  sim:potential{ elements = d:face("zmin"), value = 0.05, name = "top" }
  sim:potential{ face = "zmax", value = 0.0, name = "bottom" }  -- a face electrode: its contacts are restored too
  sim:temperature{ elements = d:face("xmin"), value = 293.15, name = "cold side" }
  sim:heat_flux{ elements = d:face("xmax"), value = 0.05, name = "heater" }
  return sim
end

-- Every value the continuation depends on, compared bit for bit (==).
local function same(a, b, what)
  assert(a:time() == b:time(), what .. ": time " .. a:time() .. " vs " .. b:time())
  local ta, tb = a:thermal_state(), b:thermal_state()
  assert(ta.heat_in == tb.heat_in, what .. ": heat in")
  for i = 0, d:count() - 1 do
    assert(a:temperature_at(i) == b:temperature_at(i), what .. ": temperature of element " .. i)
    assert(a:potential_at(i) == b:potential_at(i), what .. ": potential of element " .. i)
  end
  for k = 0, d:bond_count() - 1 do
    assert(a:bond_current(k) == b:bond_current(k), what .. ": current of bond " .. k)
  end
end

local checked = 0
for _, case in ipairs{ {"explicit", 0.0}, {"implicit", 2e-5} } do
  local stepping, dt = case[1], case[2]
  local reference = build(stepping)
  if dt == 0 then dt = 0.05 * reference:run{ duration = 1e-12, progress = false }.step_limit end
  reference = build(stepping)
  local whole = reference:run{ end_time = 80 * dt, dt = dt, progress = false }
  assert(whole.steps == 80, stepping .. ": steps " .. whole.steps)
  assert(whole.electric_solves > 2, stepping .. ": the network must be solved again during the run, solved "
    .. whole.electric_solves .. " times")

  -- Cut at several steps, so that some cuts fall between two solves of the
  -- network (the continuation then uses the restored potentials and
  -- network) and some just before one (it uses the warm start).
  for _, cut in ipairs{ 13, 40, 61 } do
    local first = build(stepping)
    local part = first:run{ end_time = cut * dt, dt = dt, progress = false }
    local path = arg.dir .. "/checkpoint_" .. stepping .. ".h5"
    first:checkpoint(path)
    local resumed = ohm.restart(path)
    same(resumed, first, stepping .. " restored at step " .. cut)
    local rest = resumed:run{ end_time = 80 * dt, dt = dt, progress = false }
    assert(part.steps + rest.steps == 80, stepping .. ": steps " .. part.steps .. " + " .. rest.steps)
    same(resumed, reference, stepping .. " continued from step " .. cut)
    -- The electrode figures follow from the same bits.
    assert(resumed:electrode("top").current == reference:electrode("top").current, "electrode current")
  end
  local path = arg.dir .. "/checkpoint_" .. stepping .. ".h5"

  -- A checkpoint written by the run itself (every 25 steps and at the end)
  -- holds its last step; it is a state file too.
  local during = build(stepping)
  local r = during:run{ end_time = 80 * dt, dt = dt, progress = false, checkpoint = path, checkpoint_every = 25 }
  assert(r.checkpoints == 4, "checkpoints written: " .. r.checkpoints)
  same(ohm.restart(path), reference, stepping .. " run checkpoint")
  assert(ohm.load(path):count() == d:count(), "a checkpoint loads as a state file")
  checked = checked + 1
end

-- A scene that was never solved or run restarts as it was.
local fresh = build("explicit")
local path = arg.dir .. "/checkpoint_fresh.h5"
fresh:checkpoint(path)
local back = ohm.restart(path)
assert(back:time() == 0 and back:temperature_at(0) == 293.15, "fresh scene")
back:solve()
fresh:solve()
assert(back:potential_at(5) == fresh:potential_at(5), "a restarted fresh scene solves the same")

-- What ohm.restart refuses.
local function fails(pattern, f, ...)
  local ok, err = pcall(f, ...)
  assert(not ok, "expected an error matching " .. pattern)
  assert(tostring(err):find(pattern, 1, true), "unexpected message: " .. tostring(err))
end
local state = arg.dir .. "/checkpoint_state_only.h5"
ohm.save(fresh, state)
fails("no /checkpoint group (a state file from ohm.save?", ohm.restart, state)
fails("/nonexistent/ck.h5", ohm.restart, "/nonexistent/ck.h5")
fails("/nonexistent/ck.h5", fresh.checkpoint, fresh, "/nonexistent/ck.h5")
fails("give exactly one of duration", fresh.run, fresh, { progress = false })
local late = ohm.restart(arg.dir .. "/checkpoint_implicit.h5")  -- at t = 80 x 2e-5 s
fails("must come after the scene's time", late.run, late, { end_time = 1e-3, dt = 2e-5, progress = false })
print("checkpoint_restart: " .. checked .. " steppings continued bit for bit; all checks passed")
