-- A runtime error on line 6 (indexing a nil global).
local steel = ohm.material{ name = "steel", resistivity = 1e-6 }
local bar = ohm.cylinder{ radius = 1e-3, length = 5e-3 }
print(bar)

local r = steel_missing.resistivity
