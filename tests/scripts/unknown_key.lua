-- A misspelt key on line 3 must not pass silently.

local steel = ohm.material{ name = "steel", resistivty = 1e-6 }
