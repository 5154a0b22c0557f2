-- A run far longer than the test waits: tests/interrupt.cmake sends SIGINT
-- (or SIGTERM) after a moment. The run must finish its step, write it, close
-- arg.out so that it loads, and stop with a message and a non-zero exit.
local s = 1e-4
local steel = ohm.material{ name = "steel", density = 7900, resistivity = 0.73e-6, specific_heat = 500,
  conductivity = 15 }
local d = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {3 * s, 3 * s, 7 * s} }, spacing = s, material = steel }
local sim = ohm.scene{ domain = d, electric = { solver = "lu" }, thermal = {} }
sim:potential{ elements = d:face("zmin"), value = 0.01, name = "top" }
sim:potential{ elements = d:face("zmax"), value = 0.0, name = "bottom" }
print("interrupted_run: started")
io.stdout:flush()
sim:run{ duration = 1e4, output = arg.out, every = 1000, progress = false }  -- ~10^8 steps
print("interrupted_run: the run was not interrupted")
