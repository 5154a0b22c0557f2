-- surfaces = "voronoi" end to end: a scene conducts through the faces of
-- the Laguerre tessellation, its heat capacity is that of the cells (which
-- tile the container), it continues bit for bit from a checkpoint, and the
-- errors a user can make are named.
local steel = ohm.material{ name = "steel", density = 7900, resistivity = 0.73e-6, specific_heat = 500,
  conductivity = 15 }
local radius, length = 1e-3, 5e-3
local bar = ohm.cylinder{ radius = radius, length = length }
local d = ohm.pack{ shape = bar, count = 400, material = steel, seed = 3 }

local function build()
  local sim = ohm.scene{ domain = d, electric = { surfaces = "voronoi", tolerance = 1e-12 },
                         thermal = { surfaces = "voronoi" } }
  sim:potential{ elements = d:face("zmin"), value = 0.1, name = "top" }
  sim:potential{ elements = d:face("zmax"), value = 0.0, name = "bottom" }
  return sim
end
local sim = build()
local faces = sim:domain()
assert(faces:count() == d:count(), "same elements")
assert(faces:bond_count() > d:bond_count(), "the faces outnumber the contacts: " .. faces:bond_count())
local r = sim:solve()
assert(r.surfaces:find("voronoi", 1, true), r.surfaces)
-- 400 elements: the electrode layers (element centres, about one radius
-- inside each end face) shorten the bar by about 2 r / l = 11 %.
local r_th = 0.73e-6 * length / (math.pi * radius ^ 2)
assert(r.resistance < r_th and r.resistance > 0.8 * r_th, "R " .. r.resistance .. " vs " .. r_th)
-- Capacity: rho c times the cells, which tile the cylinder (the curved wall
-- is cut by tangent planes: a little more, never less).
local capacity = sim:thermal_state().capacity / (7900 * 500 * math.pi * radius ^ 2 * length)
assert(capacity >= 1 - 1e-9 and capacity < 1.005, "capacity / (rho c V) = " .. capacity)

-- Face electrodes: the potential on the end faces themselves, each face
-- element joined to it by its half-cell; R is then the resistance between
-- the faces, as rho l / A is (tests/unit/test_face_electrode.cpp has the
-- exact lattice case). ngspice solves the same network, contacts included.
local faced = ohm.scene{ domain = d, electric = { surfaces = "voronoi", tolerance = 1e-12 } }
faced:potential{ face = "zmin", value = 0.1, name = "top" }
faced:potential{ face = "zmax", value = 0.0, name = "bottom" }
local rf = faced:solve()
local face_error = rf.resistance / r_th - 1
assert(math.abs(face_error) < 0.03, "face electrodes: R / (rho l / A) - 1 = " .. face_error)
local check = ohm.spice_check(faced)
assert(check.passed, "ngspice disagrees with the face electrodes")
assert(faced:electrode("top").count <= #d:face("zmin"), "face electrode elements")

-- A checkpoint carries the tessellation: the continuation is the same bits.
local dt = 2e-6
local whole = build()
whole:run{ end_time = 40 * dt, dt = dt, progress = false }
local first = build()
first:run{ end_time = 15 * dt, dt = dt, progress = false }
local path = arg.dir .. "/voronoi_checkpoint.h5"
first:checkpoint(path)
local resumed = ohm.restart(path)
resumed:run{ end_time = 40 * dt, dt = dt, progress = false }
for i = 0, d:count() - 1 do
  assert(resumed:temperature_at(i) == whole:temperature_at(i), "temperature of element " .. i)
end
assert(resumed:solve().resistance == whole:solve().resistance, "resistance after restart")

local function fails(pattern, f, ...)
  local ok, err = pcall(f, ...)
  assert(not ok, "expected an error matching " .. pattern)
  assert(tostring(err):find(pattern, 1, true), "unexpected message: " .. tostring(err))
end
fails("must be given to both electric and thermal", ohm.scene,
  { domain = d, electric = { surfaces = "voronoi" }, thermal = {} })
local state = arg.dir .. "/voronoi_domain.h5"
ohm.save(d, state)
fails("no container shape", ohm.scene, { domain = ohm.load(state), electric = { surfaces = "voronoi" } })
fails("unknown surface model 'laguerre' (models: table, voronoi)", ohm.scene,
  { domain = d, electric = { surfaces = "laguerre" } })
print(string.format("voronoi_api: %d faces for %d contact bonds, R / (rho l / A) = %.4f (centres), %.4f (faces), "
  .. "capacity ratio %.5f; all checks passed", faces:bond_count(), d:bond_count(), r.resistance / r_th,
  rf.resistance / r_th, capacity))
