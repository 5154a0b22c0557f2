-- An error inside a d:select callback (line 7) is reported with both
-- locations: the callback's and the call's (line 9).
local m = ohm.material{ name = "m", resistivity = 1e-6 }
local d = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {1e-3, 1e-3, 1e-3} },
  spacing = 2.5e-4, material = m }
local function broken(x, y, z, r)
  return x < nothing.here
end
local s = d:select(broken)
