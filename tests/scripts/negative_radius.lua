-- A negative radius on line 3.

local ball = ohm.sphere{ center = {0, 0, 0}, radius = -1e-3 }
