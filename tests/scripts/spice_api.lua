-- The SPICE functions from Lua: export, read back, solve, check against
-- ngspice, on a 3 x 3 x 4 cubic block (R = 3 rho / (9 s) between its z faces,
-- by hand), then the errors a user can make. arg.dir: a folder to write in.
local rho, s = 1e-6, 1e-4
local m = ohm.material{ name = "m", resistivity = rho }
local d = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {3 * s, 3 * s, 4 * s} }, spacing = s, material = m }
local sim = ohm.scene{ domain = d, electric = { tolerance = 1e-13 } }
sim:potential{ elements = d:face("zmin"), value = 1.0, name = "top" }
sim:potential{ elements = d:face("zmax"), value = 0.0, name = "bottom" }
local r = sim:solve()
local expected = 3 * rho / (9 * s)
assert(math.abs(r.resistance / expected - 1) < 1e-12, "R")

local path = arg.dir .. "/block.cir"
ohm.export_spice(sim, path)
local text = io.open(path):read("a")
assert(text:match("\n%.control\nrun\n") and text:match("write block%.raw\n") and text:match("\n%.op\n"),
  "the exported deck runs .op and writes its raw file")
assert(text:match("\nr0 e0 e%d+ [%d.e+-]+\n"), "r<bond> e<i> e<j> value")
local net = ohm.read_spice(path)
assert(net:nodes() == d:count() and net:resistors() == d:bond_count(), tostring(net))
local sol = net:solve{ solver = "lu" }
-- The nine top sources carry the electrode current between them.
local total = 0
for name, i in pairs(sol.current) do
  if name:match("^vset0_") then total = total - i end
end
assert(math.abs(total / r.current - 1) < 1e-12, "source currents: " .. total .. " vs " .. r.current)
assert(math.abs(sol.potential.e0 - 1.0) < 1e-12, "potential of a top element")

local c = ohm.spice_check(sim, { path = arg.dir .. "/check.cir", keep = true })
assert(c.passed and c.nodes == d:count() and c.resistors == d:bond_count(), c.summary)
assert(c.potential_error < 1e-9 and c.current_error < 1e-7, c.summary)
local kept = io.open(arg.dir .. "/check.raw")
assert(kept, "keep = true keeps ngspice's raw file")
kept:close()
local c2 = ohm.spice_check(net, { solver = "cg" })
assert(c2.passed, c2.summary)
-- A window: the middle layer, pinned by the layers around it.
local window = d:select(function(x, y, z, r) return z > s and z < 2 * s end)
local c3 = ohm.spice_check(sim, { region = window })
assert(c3.passed and c3.nodes == 9, c3.summary)

-- Errors name what is wrong.
local function fails(pattern, f, ...)
  local ok, err = pcall(f, ...)
  assert(not ok and err:match(pattern), "expected '" .. pattern .. "', got " .. tostring(err))
end
fails("ohm.spice_check: unknown key 'kep' %(did you mean 'keep'%?%)", ohm.spice_check, sim, { kep = true })
fails("key 'keep' must be true or false", ohm.spice_check, sim, { keep = 1 })
fails("argument 1 must be a scene or a netlist", ohm.spice_check, d)
fails("argument 1 must be a scene", ohm.export_spice, net, path)
fails("the region %(select%(%) at .-%) is empty", ohm.export_spice, sim, path, { region = d:select(function() return false end) })
fails("cannot write '/nonexistent/x.cir'", ohm.export_spice, sim, "/nonexistent/x.cir")
fails("cannot read netlist", ohm.read_spice, arg.dir .. "/none.cir")
local bad = io.open(arg.dir .. "/bad.cir", "w")
bad:write("mangled\nR1 a 0 1k\nR2 a b@ 2k\n.end\n")
bad:close()
fails("bad.cir:3: bad node name 'b@'", ohm.read_spice, arg.dir .. "/bad.cir")
print("spice_api: all checks passed")
