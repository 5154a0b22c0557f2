-- A negative density on line 3.

local m = ohm.material{ name = "x", density = -7900 }
