-- Every physical number a script can give, swept over NaN, +inf and -inf
-- (refused everywhere: "must be a finite number") and, for the ones that
-- must be positive, over -1 and 0 (refused: "positive"); signed quantities
-- (potentials, currents, fluxes, EMFs, coordinates) accept -1 and 0. Each
-- refusal must be a Lua error naming the function and the key.
local inf, nan = math.huge, 0 / 0
local steel = { resistivity = 0.73e-6, density = 7900, specific_heat = 500, conductivity = 15, young = 2.1e11,
  poisson = 0.3 }
local function with(t, key, v) local c = {} for k, x in pairs(t) do c[k] = x end c[key] = v return c end
local box = ohm.box{ min = {0, 0, 0}, max = {1e-3, 1e-3, 2e-3} }
local d = ohm.lattice{ shape = box, spacing = 2.5e-4, material = ohm.material(steel) }

-- name, the key the message names, must the value be positive (true),
-- signed (false) or neither (nil: a range of its own), function(v)
local cases = {}
local function case(name, key, positive, f) cases[#cases + 1] = { name = name, key = key, positive = positive, f = f } end
for key in pairs(steel) do
  -- (poisson lies in (-1, 0.5): checked by the material tests, not swept here)
  case("ohm.material", key, key ~= "poisson" or nil, function(v) return ohm.material(with(steel, key, v)) end)
end
case("ohm.cylinder", "radius", true, function(v) return ohm.cylinder{ radius = v, length = 1e-3 } end)
case("ohm.cylinder", "length", true, function(v) return ohm.cylinder{ radius = 1e-3, length = v } end)
case("ohm.sphere", "radius", true, function(v) return ohm.sphere{ radius = v } end)
case("ohm.torus", "minor", true, function(v) return ohm.torus{ major = 1e-3, minor = v } end)
case("ohm.torus", "major", true, function(v) return ohm.torus{ major = v, minor = 1e-4 } end)
case("ohm.box", "max", false, function(v) return ohm.box{ min = {-2, 0, 0}, max = {v, 1, 1} } end)
case("ohm.sphere", "center", false, function(v) return ohm.sphere{ center = {v, 0, 0}, radius = 1 } end)
case("ohm.lattice", "spacing", true, function(v) return ohm.lattice{ shape = box, spacing = v, material = ohm.material(steel) } end)
case("ohm.pack", "count", true, function(v) return ohm.pack{ shape = box, count = v, material = ohm.material(steel), progress = false } end)
case("ohm.pack", "mean_radius", true, function(v) return ohm.pack{ shape = box, mean_radius = v, material = ohm.material(steel), progress = false } end)
case("ohm.scene", "tolerance", true, function(v) return ohm.scene{ domain = d, electric = { tolerance = v } } end)
case("ohm.scene", "relaxation", true, function(v) return ohm.scene{ domain = d, electric = { solver = "ssor-cg", relaxation = v } } end)
case("ohm.scene", "initial", true, function(v) return ohm.scene{ domain = d, thermal = { initial = v } } end)
case("domain:face", "tolerance", nil, function(v) return d:face("zmin", { tolerance = v }) end)  -- zero or positive
local function solved(setup)
  return function(v)
    local s = ohm.scene{ domain = d, electric = {}, thermal = {} }
    setup(s, v)
    return s:solve()
  end
end
case("sim:potential", "value", false, solved(function(s, v)
  s:potential{ elements = d:face("zmin"), value = v }
  s:potential{ elements = d:face("zmax"), value = 0 }
end))
case("sim:current", "value", false, solved(function(s, v)
  s:potential{ elements = d:face("zmax"), value = 0 }
  s:current{ elements = d:face("zmin"), value = v }
end))
case("sim:emf", "value", false, solved(function(s, v)
  s:potential{ elements = d:face("zmax"), value = 0 }
  s:emf{ bonds = {0}, value = v }
end))
case("sim:temperature", "value", true, function(v)
  local s = ohm.scene{ domain = d, thermal = {} }
  s:temperature{ elements = d:face("zmin"), value = v }
  return s:steady()
end)
case("sim:heat_flux", "value", false, function(v)
  local s = ohm.scene{ domain = d, thermal = {} }
  s:temperature{ elements = d:face("zmax"), value = 300 }
  s:heat_flux{ elements = d:face("zmin"), value = v }
  return s:steady()
end)
case("sim:run", "duration", true, function(v) return ohm.scene{ domain = d, thermal = {} }:run{ duration = v, progress = false } end)
case("sim:run", "dt", true, function(v)
  return ohm.scene{ domain = d, thermal = { stepping = "implicit" } }:run{ duration = 1e-3, dt = v, progress = false }
end)

local checked = 0
for _, c in ipairs(cases) do
  for _, v in ipairs({ nan, inf, -inf }) do
    local ok, err = pcall(c.f, v)
    assert(not ok, c.name .. " accepted " .. c.key .. " = " .. tostring(v))
    err = tostring(err)
    assert(err:find(c.name, 1, true) and err:find(c.key, 1, true) and err:find("finite", 1, true),
      c.name .. " " .. c.key .. " = " .. tostring(v) .. ": unclear message: " .. err)
    checked = checked + 1
  end
  for _, v in ipairs({ -1, 0 }) do
    local ok, err = pcall(c.f, v)
    if c.positive == nil then
      -- its own range
    elseif c.positive then
      assert(not ok, c.name .. " accepted " .. c.key .. " = " .. v)
      assert(tostring(err):find(c.key, 1, true), c.name .. " " .. c.key .. " = " .. v .. ": unclear message: " .. tostring(err))
    else
      assert(ok, c.name .. " refused the signed value " .. c.key .. " = " .. v .. ": " .. tostring(err))
    end
    checked = checked + 1
  end
end
print(string.format("bad_numbers: %d values in %d parameters checked", checked, #cases))
