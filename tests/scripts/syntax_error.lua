-- A script with a syntax error on line 4: ohmdem must say file:line and fail.
local steel = ohm.material{ name = "steel", resistivity = 1e-6 }

local x = = 3
