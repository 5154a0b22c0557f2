-- The Lua API end to end, with results known by hand: a 5 x 4 x 3 cubic
-- lattice in a box that it fills exactly.
local function near(a, b, tol, what)
  assert(math.abs(a - b) <= tol * math.max(math.abs(b), 1e-300),
    string.format("%s: got %.17g, expected %.17g", what, a, b))
end

local m = ohm.material{ name = "copper", resistivity = 1.7e-8, density = 8960 }
assert(m.name == "copper" and m.resistivity == 1.7e-8 and m.young == nil, "material fields")

local s = 1e-4
local box = ohm.box{ min = {0, 0, 0}, max = {5 * s, 4 * s, 3 * s} }
near(box:volume(), 60 * s ^ 3, 1e-12, "box volume")
assert(box:contains(s, s, s) and not box:contains(-s, s, s), "box contains")
near(box:distance(2.5 * s, 2 * s, 1.5 * s), -1.5 * s, 1e-12, "box centre distance")
local b = box:bounds()
assert(b.min[1] == 0 and b.max[1] == 5 * s and b.max[3] == 3 * s, "box bounds")

local d = ohm.lattice{ shape = box, spacing = s, material = m }
assert(d:count() == 60, "count " .. d:count())
-- bonds along x: 4*4*3, along y: 5*3*3, along z: 5*4*2
assert(d:bond_count() == 48 + 45 + 40, "bond count " .. d:bond_count())
near(d:coordination(), 2 * 133 / 60, 1e-14, "coordination")
near(d:packing_fraction(), math.pi / 6, 1e-12, "packing fraction of a filled box")
local h = d:coordination_histogram()
-- corners 3 bonds (8), edge elements 4, face elements 5, interior 6 (3*2*1 = 6)
assert(h[3] == 8 and h[6] == 6, "histogram corners/interior")

assert(#d:face("zmin") == 20 and #d:face("xmax") == 12, "face counts")
local low = d:select(function(x, y, z, r) return z < s end)
assert(#low == 20, "select")
for _, i in ipairs(low:ids()) do assert(d:face("zmin"):contains(i), "select = face zmin") end
local x, y, z = d:position(0)
assert(d:radius(0) == s / 2 and #d:neighbors(0) >= 3, "element queries")

-- CSG: a box minus a sphere at its centre
local hollow = ohm.difference(box, ohm.sphere{ center = {2.5 * s, 2 * s, 1.5 * s}, radius = s })
assert(not hollow:contains(2.5 * s, 2 * s, 1.5 * s) and hollow:contains(0.1 * s, 0.1 * s, 0.1 * s), "difference")
near(hollow:volume(), 60 * s ^ 3 - 4 / 3 * math.pi * s ^ 3, 1e-3, "difference volume")
local both = ohm.union(ohm.sphere{ radius = 1 }, ohm.sphere{ center = {3, 0, 0}, radius = 1 })
near(both:bounds().max[1], 4, 0, "union bounds")
local lens = ohm.intersection(ohm.sphere{ radius = 1 }, ohm.sphere{ center = {1, 0, 0}, radius = 1 })
near(lens:volume(), 5 * math.pi / 12, 1e-3, "lens volume (two unit spheres one radius apart)")

-- Errors are catchable and say what is wrong.
local ok, err = pcall(d.face, d, "top")
assert(not ok and err:match("unknown face 'top'"), tostring(err))
ok, err = pcall(ohm.lattice, { shape = box, spacing = s, material = m, arangement = "fcc" })
assert(not ok and err:match("did you mean 'arrangement'"), tostring(err))
ok, err = pcall(ohm.lattice, { shape = box, spacing = 1, material = m })
assert(not ok and err:match("larger than the shape"), tostring(err))
ok, err = pcall(ohm.load, "no_such_file.h5")
assert(not ok and err:match("not an HDF5 file"), tostring(err))

-- Beam bonds: a tension test of the cubic lattice gives E = E_mu pi r_mu^2 / s^2, nu = 0.
local tension = ohm.tension_test(d, { young = 1e11, radius_ratio = 0.5 })
near(tension.young, 1e11 * math.pi * (0.25 * s) ^ 2 / s ^ 2, 1e-9, "lattice tension E")
assert(math.abs(tension.poisson) < 1e-9 and tension.left_out == 0, "lattice tension nu")
ok, err = pcall(ohm.tension_test, d, { young = 1e11 })
assert(not ok and err:match("ohm.tension_test: .*radius_ratio"), tostring(err))
ok, err = pcall(ohm.calibrate_beams, d, { young = 210e9, poisson = 0.3 })
assert(not ok and err:match("out of reach of this domain"), tostring(err))

-- Save and load keep everything the queries see.
local path = os.tmpname() .. ".h5"
ohm.save(d, path)
local e = ohm.load(path)
assert(e:count() == d:count() and e:bond_count() == d:bond_count(), "reload counts")
near(e:packing_fraction(), d:packing_fraction(), 0, "reload packing fraction")
assert(#e:face("zmin") == 20, "reload faces")
os.remove(path)
os.remove((path:gsub("%.h5$", ".xmf")))
print("lua_api: all checks passed")
