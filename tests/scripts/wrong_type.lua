-- A string where a number belongs, on line 4.
local steel = ohm.material{ name = "steel", resistivity = 1e-6 }

local bar = ohm.cylinder{ radius = "1 mm", length = 5e-3 }
