-- A misspelt ohm.pack key on line 4.
local m = ohm.material{ name = "m", resistivity = 1e-6 }
local bar = ohm.cylinder{ radius = 1e-3, length = 5e-3 }
local d = ohm.pack{ shape = bar, cout = 1000, material = m }
