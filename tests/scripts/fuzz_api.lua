-- Fuzzing the Lua API for a bounded time (issue 8, point 5): every ohm
-- function and every domain, set and scene method is called again and again
-- with random arguments (nil, booleans, numbers from 0 to 1e300 with NaN and
-- infinities, strings, tables of known and unknown keys, arrays, functions
-- and the objects made so far). The process must not crash, and every
-- failure must come back as a Lua error carrying a message. Reproducible:
-- arg.seed (default 1); bounded: arg.seconds (default 10).
--   ohmdem tests/scripts/fuzz_api.lua seed=7 seconds=60 dir=/tmp
-- Calls that would run for long by design (sim:run, sim:steady, ohm.pack
-- of many elements) get bounded arguments: the point is input handling.
local seed = arg.seed or 1
local seconds = arg.seconds or 10
local dir = arg.dir or "."
math.randomseed(seed)

local keys = { "radius", "length", "center", "min", "max", "axis", "major", "minor", "spacing", "arrangement",
  "material", "shape", "count", "seed", "mean_radius", "radius_spread", "bond_tolerance", "target_overlap",
  "progress", "name", "density", "resistivity", "specific_heat", "conductivity", "young", "poisson",
  "resistivity_coefficient", "reference_temperature", "domain", "electric", "thermal", "solver", "tolerance",
  "max_iterations", "floating", "surfaces", "elements", "value", "bonds", "initial", "eta", "stepping",
  "tolerance", "region", "path", "keep", "n", "alpha", "fv", "resolve_tolerance", "radius_ratio", "strain",
  "micro_poisson", "young", "strength", "damping", "length_tolerance", "mechanics", "record_every",
  "thermal_every", "contacts", "contact_resistance", "relaxation", "aggregate_rows", "sweep_parts", "bogus", "" }
local strings = { "", "zmin", "zmax", "xmin", "x", "z", "cg", "amg-cg", "ssor-cg", "deflated-ssor-cg", "lu", "ldlt",
  "cholesky", "eigen-cg",
  "explicit", "implicit", "drop", "error", "table", "fcc", "cubic", "steel", "holm", "none", "\0", string.rep("a", 300),
  dir .. "/fuzz.h5", dir .. "/fuzz.cir", dir .. "/missing/x.h5", "/", "nan" }
local numbers = { 0, -0.0, 1, -1, 2, 3, 6, 12, 0.5, 1e-3, 5e-4, 2e-4, 1e-4, 1e-6, 1e-12, -1e-3, 1e3, 1e9, 1e300,
  -1e300, 2 ^ 31, -(2 ^ 31), 2 ^ 53, 0 / 0, math.huge, -math.huge, math.pi, 293.15, 7900, 0.73e-6, 15, 500 }
local made = {}  -- objects made so far: materials, shapes, domains, sets, scenes, netlists

local function pick(t) return t[math.random(#t)] end
local value
local function random_table(depth)
  local t = {}
  if math.random() < 0.3 then
    for i = 1, math.random(0, 4) do t[i] = value(depth + 1) end
  else
    for _ = 1, math.random(0, 5) do t[pick(keys)] = value(depth + 1) end
  end
  return t
end
value = function(depth)
  depth = depth or 0
  local r = math.random()
  if r < 0.08 then return nil
  elseif r < 0.14 then return math.random() < 0.5
  elseif r < 0.42 then return pick(numbers)
  elseif r < 0.55 then return pick(strings)
  elseif r < 0.75 and depth < 3 then return random_table(depth)
  elseif r < 0.80 then return function(...) return pick(numbers) > 0 end
  elseif #made > 0 then return pick(made)
  else return pick(numbers) end
end

-- A small valid world to start from, so that methods have receivers.
local steel = ohm.material{ name = "steel", density = 7900, resistivity = 0.73e-6, specific_heat = 500,
  conductivity = 15 }
local box = ohm.box{ min = {0, 0, 0}, max = {4e-4, 4e-4, 8e-4} }
local d = ohm.lattice{ shape = box, spacing = 1e-4, material = steel }
local sim = ohm.scene{ domain = d, electric = {}, thermal = {} }
local bonded = ohm.scene{ domain = d, electric = { contact_resistance = "holm" }, thermal = {},
  mechanics = { young = 1e12, radius_ratio = 0.5, strength = 1e9 } }
for _, o in ipairs({ steel, box, d, sim, bonded, d:face("zmin"), d:face("zmax") }) do made[#made + 1] = o end

local functions = {}
for name, f in pairs(ohm) do
  if type(f) == "function" then functions[#functions + 1] = { "ohm." .. name, f } end
end
table.sort(functions, function(a, b) return a[1] < b[1] end)
local function methods_of(object)
  local list = {}
  local mt = getmetatable(object)
  local index = mt and mt.__index
  if type(index) == "table" then
    for name, f in pairs(index) do
      if type(f) == "function" then list[#list + 1] = { name, f } end
    end
  end
  table.sort(list, function(a, b) return a[1] < b[1] end)
  return list
end

-- Bounded versions of the calls that run for long by design.
local bounded = {
  ["ohm.pack"] = function(f, t)
    if type(t) == "table" then
      t.count = math.min(tonumber(t.count) or 50, 60)
      t.mean_radius = nil
      t.progress = false
    end
    return f(t)
  end,
  ["ohm.lattice"] = function(f, t)
    -- A random shape and spacing could ask for 10^8 elements: keep the
    -- given shape small (the shapes themselves are fuzzed through their
    -- constructors), the spacing no finer than 5e-5.
    if type(t) == "table" then
      if type(t.spacing) == "number" and t.spacing == t.spacing then t.spacing = math.max(t.spacing, 5e-5) end
      if t.shape ~= nil then t.shape = box end
    end
    return f(t)
  end,
  run = function(f, s, t)
    if type(t) == "table" then
      t.duration = math.min(tonumber(t.duration) or 1e-6, 1e-6)
      -- With mechanics (stiff random beams: a tiny stable step) at most ~300 steps.
      local ok, state = pcall(function() return s:mechanics_state() end)
      if ok and type(state) == "table" then t.duration = math.min(t.duration, 300 * state.stable_step) end
      t.progress = false
      if t.dt ~= nil then t.dt = 1e-7 end
    end
    return f(s, t)
  end,
}

-- Files go to dir only: a relative path the fuzzer hands to a function that
-- writes (ohm.save, ohm.export_spice, sim:checkpoint, or a table's output,
-- checkpoint or path key) is put under dir, never in the working directory.
local function confine(v)
  if type(v) == "string" and v:sub(1, 1) ~= "/" then return dir .. "/" .. v end
  return v
end
local writes_to_second = { ["ohm.save"] = true, ["ohm.export_spice"] = true, checkpoint = true }
local function confine_paths(name, args)
  if writes_to_second[name] then args[2] = confine(args[2]) end
  for _, a in ipairs(args) do
    if type(a) == "table" then
      for _, key in ipairs({ "output", "checkpoint", "path" }) do a[key] = confine(a[key]) end
    end
  end
end

local calls, errors, start = 0, 0, os.clock()
while os.clock() - start < seconds do
  local name, f, args
  if math.random() < 0.5 then
    local entry = pick(functions)
    name, f = entry[1], entry[2]
    args = { value(), value(), value() }
  else
    local receiver = pick(made)
    local methods = methods_of(receiver)
    if #methods == 0 then goto continue end
    local entry = pick(methods)
    name, f = entry[1], entry[2]
    args = { math.random() < 0.9 and receiver or value(), value(), value() }
  end
  do
    confine_paths(name, args)
    local wrap = bounded[name]
    local ok, result
    if wrap then ok, result = pcall(wrap, f, args[1], args[2], args[3])
    else ok, result = pcall(f, args[1], args[2], args[3]) end
    calls = calls + 1
    if not ok then
      errors = errors + 1
      assert(type(result) == "string" and #result > 0, name .. ": an error without a message")
    elseif type(result) == "userdata" and #made < 200 then
      made[#made + 1] = result
    end
  end
  ::continue::
end
print(string.format("fuzz_api: %d calls in %.0f s (seed %d), %d of them refused with a message, no crash", calls,
  os.clock() - start, seed, errors))
