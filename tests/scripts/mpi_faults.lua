-- Faults in a distributed run (tests/CMakeLists.txt runs it under mpirun):
--   fault=one_rank  the last rank raises an error while the others go on to
--                   a solve that needs it: the job must end with its message
--                   (MPI_Abort), not wait for it forever;
--   fault=inputs    the ranks ask for different domains (the last rank
--                   another spacing): refused before rank 0 makes it (it
--                   makes the domain for all), on every rank;
--   fault=direct    a direct solver, which runs on one rank only: refused;
--   fault=heat      the same for a thermal run (no electrical solve);
--   fault=sets      the same domain, but the last rank asks for another
--                   electrode set (rank 0 answers for all): refused;
--   fault=values    the same domain and sets, but the last rank imposes
--                   another potential: refused before solving;
--   fault=flux      the same for a heat flux: refused before stepping;
--   fault=nested    domain:select's function, which rank 0 runs alone,
--                   asks the domain for a face, which needs every rank:
--                   refused on rank 0 and so on every rank, not a hang.
local fault = arg.fault
local last = ohm.rank == ohm.ranks - 1
local spacing = ((fault == "inputs" or fault == "heat") and last) and 2.5e-4 or 2e-4
local d = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {2e-3, 2e-3, 5e-3} }, spacing = spacing,
  material = ohm.material{ resistivity = 0.73e-6, density = 7900, specific_heat = 500, conductivity = 15 } }
if fault == "nested" then
  d:select(function(x, y, z, r) return #d:face("zmin") > 0 end)
end
if fault == "heat" or fault == "flux" then
  local hot = ohm.scene{ domain = d, thermal = {} }
  hot:heat_flux{ elements = d:face("zmax"), value = (fault == "flux" and last) and 2.0 or 1.0 }
  hot:run{ duration = 1e-3, progress = false }
  print("mpi_faults: no fault raised")
  return
end
local sim = ohm.scene{ domain = d, electric = { solver = fault == "direct" and "lu" or "cg" } }
sim:potential{ elements = d:face("zmin"), value = (fault == "values" and last) and 2.0 or 1.0 }
sim:potential{ elements = (fault == "sets" and last) and d:face("zmax", {tolerance = 3}) or d:face("zmax"), value = 0.0 }
if fault == "one_rank" and last then error("rank " .. ohm.rank .. " gives up here") end
sim:solve()
print("mpi_faults: no fault raised")
