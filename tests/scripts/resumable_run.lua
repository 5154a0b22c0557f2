-- A run that a signal may stop, and its continuation (tests/checkpoint_resume.cmake):
--   mode=run     build the scene, run to the end time with checkpoint = arg.checkpoint
--                (every 200 steps and on SIGINT / SIGTERM), save the end state to arg.out
--   mode=resume  ohm.restart(arg.checkpoint), run on to the same end time, save to arg.out
-- The end states of an uninterrupted run and of an interrupted one resumed
-- must be the same file, bit for bit (h5diff).
local dt, steps = 2e-6, tonumber(arg.steps or 18000)
local sim
if arg.mode == "resume" then
  sim = ohm.restart(arg.checkpoint)
  print(string.format("resumable_run: restarted at t = %.17g s", sim:time()))
else
  local s = 1e-4
  local steel = ohm.material{ name = "steel", density = 7900, resistivity = 0.73e-6, specific_heat = 500,
    conductivity = 15, resistivity_coefficient = 4e-3, reference_temperature = 293.15 }
  local d = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {12 * s, 12 * s, 30 * s} }, spacing = s,
    material = steel }
  sim = ohm.scene{ domain = d, electric = { solver = "cg", tolerance = 1e-12, resolve_tolerance = 1e-3 },
                   thermal = {} }
  sim:potential{ elements = d:face("zmin"), value = 0.5, name = "top" }
  sim:potential{ elements = d:face("zmax"), value = 0.0, name = "bottom" }
  sim:temperature{ elements = d:face("xmin"), value = 293.15, name = "cold side" }
end
print("resumable_run: started")
io.stdout:flush()
local r = sim:run{ end_time = steps * dt, dt = dt, progress = false, checkpoint = arg.checkpoint,
                   checkpoint_every = 200 }
print(string.format("resumable_run: %d steps, %d electric solves, t = %.17g s", r.steps, r.electric_solves, r.time))
ohm.save(sim, arg.out)
