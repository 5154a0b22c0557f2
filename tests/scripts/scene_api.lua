-- The scene API end to end on a 4 x 3 x 6 cubic block between its z faces:
-- 12 columns of 5 bonds of rho/s each, R = 5 rho / (12 s), by hand.
local rho, s = 1e-6, 1e-4
local m = ohm.material{ name = "m", resistivity = rho }
local d = ohm.lattice{ shape = ohm.box{ min = {0, 0, 0}, max = {4 * s, 3 * s, 6 * s} }, spacing = s, material = m }
local expected = 5 * rho / (12 * s)

for _, solver in ipairs{ "cg", "ssor-cg", "cholesky", "ldlt", "lu", "eigen-cg" } do
  local sim = ohm.scene{ domain = d, electric = { solver = solver, tolerance = 1e-12, relaxation = solver == "ssor-cg" and 1.4 or nil } }
  sim:potential{ elements = d:face("zmin"), value = 2.0, name = "top" }
  sim:potential{ elements = d:face("zmax"), value = 0.0, name = "bottom" }
  local r = sim:solve()
  assert(r.converged and math.abs(r.resistance / expected - 1) < 1e-9,
    solver .. ": R = " .. tostring(r.resistance) .. ", expected " .. expected)
  assert(math.abs(r.current - 2.0 / expected) < 1e-9 * r.current, solver .. ": current")
  assert(r.relaxation == (solver == "ssor-cg" and 1.4 or nil), solver .. ": relaxation " .. tostring(r.relaxation))
  -- From zero nothing restarts, and round-off's floor is far below 1e-12.
  assert(r.residual <= 1e-12 and r.restarts == 0 and r.residual_floor > 0 and r.residual_floor < 1e-14,
    solver .. ": residual " .. r.residual .. ", restarts " .. tostring(r.restarts) .. ", floor " .. tostring(r.residual_floor))
  local top, bottom = sim:electrode("top"), sim:electrode("bottom")
  assert(top.count == 12 and math.abs(top.current + bottom.current) < 1e-9 * top.current, "electrodes")
end

do  -- deflated-ssor-cg on cubes of 8 elements: the same R, and its coarse unknowns
  local sim = ohm.scene{ domain = d, electric = { solver = "deflated-ssor-cg", tolerance = 1e-12, aggregate_rows = 8 } }
  sim:potential{ elements = d:face("zmin"), value = 2.0 }
  sim:potential{ elements = d:face("zmax"), value = 0.0 }
  local r = sim:solve()
  assert(r.solver == "deflated-ssor-cg" and r.converged and math.abs(r.resistance / expected - 1) < 1e-9,
    "deflated-ssor-cg: R = " .. tostring(r.resistance) .. ", expected " .. expected)
  assert(r.aggregates >= 4 and r.residual <= 1e-12, "deflated-ssor-cg: " .. tostring(r.aggregates) .. " aggregates")
end

do  -- ssor-cg's sweeps cut into at most sweep_parts parts (one by default at this size): the same R, the parts
  -- reported (4 asked make 3 here: the second part, one layer of the block, is all coupled to the first and joins
  -- the separator)
  for _, parts in ipairs{ 1, 4 } do
    local sim = ohm.scene{ domain = d, electric = { solver = "ssor-cg", tolerance = 1e-12, sweep_parts = parts } }
    sim:potential{ elements = d:face("zmin"), value = 2.0 }
    sim:potential{ elements = d:face("zmax"), value = 0.0 }
    local r = sim:solve()
    assert(r.converged and math.abs(r.resistance / expected - 1) < 1e-9 and r.sweep_parts <= parts and
      r.sweep_parts >= math.min(parts, 2),
      "sweep_parts = " .. parts .. ": R = " .. tostring(r.resistance) .. ", " .. tostring(r.sweep_parts) .. " parts")
  end
end

do  -- ssor-cg, the default, reports its automatic relaxation factor too
  local sim = ohm.scene{ domain = d, electric = {} }
  sim:potential{ elements = d:face("zmin"), value = 1.0 }
  sim:potential{ elements = d:face("zmax"), value = 0.0 }
  local r = sim:solve()
  assert(r.solver == "ssor-cg" and r.sweep_parts == 1, "the default solver is " .. tostring(r.solver) .. ", in " ..
    tostring(r.sweep_parts) .. " parts")
  assert(r.relaxation > 0 and r.relaxation < 2, "automatic relaxation " .. tostring(r.relaxation))
  assert(math.abs(r.resistance / expected - 1) < 1e-9, "default solver: R = " .. tostring(r.resistance))
end

do  -- a tolerance past double precision: converged at round-off's floor, the residual the real one
  for _, solver in ipairs{ "cg", "ssor-cg", "amg-cg" } do
    local sim = ohm.scene{ domain = d, electric = { solver = solver, tolerance = 1e-20 } }
    sim:potential{ elements = d:face("zmin"), value = 1.0 }
    sim:potential{ elements = d:face("zmax"), value = 0.0 }
    local r = sim:solve()
    assert(r.converged and r.residual > 1e-20 and r.residual <= r.residual_floor and r.residual_floor < 1e-13,
      solver .. ": residual " .. r.residual .. ", floor " .. r.residual_floor)
    assert(math.abs(r.resistance / expected - 1) < 1e-12, solver .. ": R at 1e-20")
  end
end

-- Potentials and currents: linear in z, every z bond carries I / 12.
local sim = ohm.scene{ domain = d, electric = {} }
sim:potential{ elements = d:face("zmin"), value = 1.0 }
sim:potential{ elements = d:face("zmax"), value = 0.0 }
local r = sim:solve()
for i = 0, d:count() - 1 do
  local _, _, z = d:position(i)
  local expected_u = 1 - (z - s / 2) / (5 * s)
  assert(math.abs(sim:potential_at(i) - expected_u) < 1e-9, "linear potential")
end

-- Two materials: the upper half 3 times as resistive. Columns: 2 bonds in
-- rho, 1 bond across (half-bonds: 2 rho / s), 2 bonds in 3 rho, per column
-- (2 + 2 + 6) rho / s, 12 columns in parallel.
d:set_material(d:select(function(x, y, z, r) return z > 3 * s end), ohm.material{ name = "resistive", resistivity = 3 * rho })
r = sim:solve()
assert(math.abs(r.resistance / ((2 + 2 + 6) * rho / s / 12) - 1) < 1e-9, "two materials: R = " .. r.resistance)

-- Errors name what is wrong.
local ok, err = pcall(ohm.scene, { domain = d, electric = { solvr = "cg" } })
assert(not ok and err:match("unknown key 'solvr' %(did you mean 'solver'%?%)"), err)
ok, err = pcall(ohm.scene, { domain = d, electric = { solver = "magic" } })
assert(not ok and err:match("unknown solver 'magic'"), err)
-- SSOR converges for a relaxation factor in (0, 2) only.
-- A small number is printed as given, not as %f's -0.000000.
ok, err = pcall(ohm.scene, { domain = d, electric = { tolerance = -1e-20 } })
assert(not ok and err:match("electric: key 'tolerance' must be positive and finite, got %-1e%-20"), err)
ok, err = pcall(ohm.scene, { domain = d, electric = { solver = "ssor-cg", relaxation = 2 } })
assert(not ok and err:match("electric: key 'relaxation' must be in %(0, 2%)"), err)
ok, err = pcall(ohm.scene, { domain = d, thermal = { solver = "ssor-cg", relaxation = 0 } })
assert(not ok and err:match("thermal: key 'relaxation' must be in %(0, 2%)"), err)
ok, err = pcall(ohm.scene, { domain = d, electric = { solver = "cg", relaxation = 1.5 } })
assert(not ok and err:match("key 'relaxation' applies to solver = \"ssor%-cg\" or \"deflated%-ssor%-cg\" only"), err)
ok, err = pcall(ohm.scene, { domain = d, electric = { solver = "ssor-cg", aggregate_rows = 8 } })
assert(not ok and err:match("key 'aggregate_rows' applies to solver = \"deflated%-ssor%-cg\" only"), err)
ok, err = pcall(ohm.scene, { domain = d, thermal = { solver = "deflated-ssor-cg", aggregate_rows = 0 } })
assert(not ok and err:match("thermal: key 'aggregate_rows'"), err)
ok, err = pcall(ohm.scene, { domain = d, electric = { sweep_parts = 0 } })
assert(not ok and err:match("electric: key 'sweep_parts'"), err)
ok, err = pcall(ohm.scene, { domain = d, thermal = { solver = "ssor-cg", sweep_parts = 2.5 } })
assert(not ok and err:match("thermal: key 'sweep_parts'"), err)
ok, err = pcall(ohm.scene, { domain = d, electric = { solver = "cg", sweep_parts = 2 } })
assert(not ok and err:match("key 'sweep_parts' applies to solver = \"ssor%-cg\" or \"deflated%-ssor%-cg\" only"), err)
ok, err = pcall(ohm.scene, { domain = d, mechanics = {} })
assert(not ok and err:match("mechanics: give young = .* or calibrate them"), err)
local bare = ohm.scene{ domain = d }
ok, err = pcall(bare.solve, bare)
assert(not ok and err:match("no electric model"), err)
local empty = ohm.scene{ domain = d, electric = {} }
ok, err = pcall(empty.solve, empty)
assert(not ok and err:match("no imposed potential"), err)
ok, err = pcall(empty.potential, empty, { elements = d:select(function() return false end), value = 1 })
assert(not ok and err:match("is empty"), err)

-- The saved scene holds the network and the solution.
local path = os.tmpname() .. ".h5"
ohm.save(sim, path)
local e = ohm.load(path)
assert(e:count() == d:count(), "reload")
os.remove(path)
os.remove((path:gsub("%.h5$", ".xmf")))
print("scene_api: all checks passed")
