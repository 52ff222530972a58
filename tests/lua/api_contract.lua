-- SPDX-License-Identifier: GPL-3.0-or-later
-- api_contract.lua — every name of the Lua API contract, on a small system,
-- with the identities between them that must hold exactly.
-- Run as `demon api_contract.lua`; any failed assert is a failure.

local demon = require "demon"

local test = require "testlib"
local eq = test.eq

-- ** The module ***********************************************************

eq(demon, _G.demon, "require 'demon' is the global demon")
assert(type(demon.version) == "string" and demon.version:match("^%d+%.%d+%.%d+$"),
       "demon.version is a version string, got " .. tostring(demon.version))
eq(type(demon.new), "function", "demon.new")

-- ** demon.new and the configuration read back ***************************

local N1, N2 = 40, 40
local sim = demon.new {
  species = {
    { name = "heavy", mass = 3, diameter = 1, count = N1 },
    { name = "light", mass = 1, diameter = 0.8, count = N2 },
  },
  packing = 0.05, aspect = 1.5,
  restitution = { { 0.9, 0.85 }, { 0.85, 0.8 } },
  walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 0.5 } },
  separators = { { x = 0.5, from = 0.4, to = 1.0 } },
  temperature = 2,
  seed = 7,
}
local N = N1 + N2

eq(sim:count(), N, "count")
local w, h = sim:box()
test.near_relative(h / w, 1.5, 1e-9, "aspect = height / width")
test.near_relative((N1 * math.pi / 4 + N2 * math.pi * 0.64 / 4) / (w * h), 0.05, 1e-9, "packing fraction")
assert(tostring(sim):match("^demon%.sim: N=80, 2 species, box [%d.]+ x [%d.]+, t=0$"),
       "tostring: " .. tostring(sim))
eq(sim:time(), 0, "time at the start")
eq(sim:collisions(), 0, "collisions at the start")
eq(sim:per_particle(), 0, "per_particle at the start")
eq(math.type(sim:events()), "integer", "events is an integer")
eq(sim:overlaps(), 0, "no overlaps after placement")

local species = sim:species()
eq(#species, 2, "two species")
eq(species[1].name, "heavy", "species order")
eq(species[2].name, "light", "species order")
eq(species[1].mass, 3, "mass read back")
eq(species[2].diameter, 0.8, "diameter read back")
eq(species[1].count, N1, "count read back")

local walls = sim:walls()
eq(walls.left, "elastic", "walls default to elastic")
eq(walls.right, "elastic", "walls default to elastic")
eq(walls.bottom.sawtooth, 1, "saw-tooth speed read back")
eq(walls.top.sawtooth, 0.5, "saw-tooth speed read back")

local seps = sim:separators()
eq(#seps, 1, "one separator")
test.near_relative(seps[1].x, 0.5, 1e-9, "separator x as a fraction")
test.near_relative(seps[1].from, 0.4, 1e-9, "separator from as a fraction")
test.near_relative(seps[1].to, 1, 1e-9, "separator to as a fraction")

local alpha = sim:restitution()
eq(alpha[1][1], 0.9, "restitution[1][1]")
eq(alpha[1][2], 0.85, "restitution[1][2]")
eq(alpha[2][1], 0.85, "restitution[2][1]")
eq(alpha[2][2], 0.8, "restitution[2][2]")
eq(sim:tc(), 0, "tc defaults to 0")
eq(sim:compartment_of(0.25), 1, "compartment_of left of the separator")
eq(sim:compartment_of(0.75), 2, "compartment_of right of the separator")

-- ** Counts, asymmetry and the particles agree ****************************

local function check_counts(what)
  local n, per = sim:count(), { heavy = 0, light = 0 }
  local counts = sim:counts()
  eq(#counts, #sim:separators() + 1, what .. ": one entry per compartment")
  local total = 0
  for c, row in ipairs(counts) do
    eq(row.total, row.heavy + row.light, what .. ": compartment " .. c .. " total")
    per.heavy, per.light = per.heavy + row.heavy, per.light + row.light
    total = total + row.total
  end
  eq(total, n, what .. ": compartments add up to N")
  for _, sp in ipairs(sim:species()) do
    eq(per[sp.name], sp.count, what .. ": compartments add up for " .. sp.name)
  end
  return counts
end

local counts = check_counts("start")
local eps, by_species = sim:asymmetry()
eq(eps, (N - 2 * counts[1].total) / (2 * N), "asymmetry from counts")
eq(by_species.heavy, (N1 - 2 * counts[1].heavy) / (2 * N1), "asymmetry of heavy")
eq(by_species.light, (N2 - 2 * counts[1].light) / (2 * N2), "asymmetry of light")

local function check_particles(what)
  local p = sim:particles()
  local n = sim:count()
  for _, f in ipairs { "x", "y", "vx", "vy", "species", "compartment" } do
    eq(#p[f], n, what .. ": particles()." .. f .. " has N entries")
  end
  local mass = {}
  for _, sp in ipairs(sim:species()) do mass[sp.name] = sp.mass end
  local e, px, py, in_comp = 0, 0, 0, {}
  local mvx2, mvy2, nheavy = 0, 0, 0
  for i = 1, n do
    local m = assert(mass[p.species[i]], what .. ": species name of particle " .. i)
    assert(p.x[i] > 0 and p.x[i] < w and p.y[i] > 0 and p.y[i] < h, what .. ": inside the box")
    e = e + 0.5 * m * (p.vx[i] ^ 2 + p.vy[i] ^ 2)
    px, py = px + m * p.vx[i], py + m * p.vy[i]
    in_comp[p.compartment[i]] = (in_comp[p.compartment[i]] or 0) + 1
    if p.species[i] == "heavy" then
      mvx2, mvy2, nheavy = mvx2 + m * p.vx[i] ^ 2, mvy2 + m * p.vy[i] ^ 2, nheavy + 1
    end
  end
  test.near_relative(sim:energy(), e, 1e-9, what .. ": energy = sum m v^2 / 2")
  local mx, my = sim:momentum()
  test.near_relative(mx, px, 1e-9 * (1 + e), what .. ": momentum x")
  test.near_relative(my, py, 1e-9 * (1 + e), what .. ": momentum y")
  for c, row in ipairs(sim:counts()) do
    eq(in_comp[c] or 0, row.total, what .. ": particles().compartment agrees with counts")
  end
  local T, Tx, Ty, nT = sim:temperature { species = "heavy" }
  eq(nT, nheavy, what .. ": temperature counts the heavy ones")
  test.near_relative(Tx, mvx2 / nheavy, 1e-9, what .. ": Tx = <m vx^2>")
  test.near_relative(Ty, mvy2 / nheavy, 1e-9, what .. ": Ty = <m vy^2>")
  test.near_relative(T, (Tx + Ty) / 2, 1e-9, what .. ": T = (Tx + Ty) / 2")
end

check_particles("start")
local T, Tx, Ty, n = sim:temperature()
eq(n, N, "temperature{} averages over all")
test.near_relative(T, (Tx + Ty) / 2, 1e-9, "T = (Tx + Ty)/2")
local _, _, _, n1 = sim:temperature { compartment = 1 }
eq(n1, counts[1].total, "temperature{compartment = 1} averages over compartment 1")
local T12, _, _, n12 = sim:temperature { species = "light", compartment = 2 }
eq(n12, counts[2].light, "temperature with both filters")
local temps = sim:temperatures()
eq(#temps, 2, "temperatures(): one entry per compartment")
eq(temps[2].light, T12, "temperatures() agrees with temperature{}")

-- ** run and its stats ****************************************************

local function totals_diff(a, b)
  return {
    time = b.time - a.time, events = b.events - a.events, collisions = b.collisions - a.collisions,
    energy_in = b.energy_in - a.energy_in, energy_lost = b.energy_lost - a.energy_lost,
    kxx = b.kinetic_integral.xx - a.kinetic_integral.xx, vxx = b.virial.xx - a.virial.xx,
    kyy = b.kinetic_integral.yy - a.kinetic_integral.yy, vyy = b.virial.yy - a.virial.yy,
  }
end

local t0 = sim:totals()
for _, k in ipairs { "time", "events", "collisions", "cell_crossings", "stale", "hits",
                     "energy_in", "energy_lost", "wall_impulse", "virial",
                     "kinetic_integral", "separators" } do
  assert(t0[k] ~= nil, "totals()." .. k .. " exists")
end
for _, k in ipairs { "left", "right", "bottom", "top", "face", "tip" } do
  eq(math.type(t0.hits[k]), "integer", "totals().hits." .. k)
end
for _, side in ipairs { "left", "right", "bottom", "top" } do
  eq(type(t0.wall_impulse[side].x), "number", "totals().wall_impulse." .. side .. ".x")
end
eq(#t0.separators, 1, "totals().separators: one per separator")
eq(type(t0.separators[1].faces.left), "number", "separator face hits")

local stats = sim:run { per_particle = 5 }
local t1 = sim:totals()
local d = totals_diff(t0, t1)
eq(stats.collisions, math.ceil(5 * N / 2), "per_particle = 5 runs ceil(5 N / 2) collisions")
eq(sim:collisions(), stats.collisions, "collisions() totals")
eq(stats.per_particle, 2 * stats.collisions / N, "stats.per_particle = 2 collisions / N")
eq(sim:per_particle(), 2 * sim:collisions() / sim:count(), "per_particle() = 2 collisions / N")
eq(stats.events, d.events, "stats.events = difference of totals")
eq(stats.events, sim:events() - t0.events, "events() totals")
eq(stats.time, d.time, "stats.time = difference of totals")
eq(stats.time, sim:time(), "time() after the first run")
eq(stats.energy_in, d.energy_in, "stats.energy_in")
eq(stats.energy_lost, d.energy_lost, "stats.energy_lost")
assert(stats.time > 0 and stats.energy_lost > 0, "the run did something")
test.near_relative(stats.pressure.xx, (d.kxx + d.vxx) / (d.time * w * h), 1e-9, "pressure.xx")
test.near_relative(stats.pressure.yy, (d.kyy + d.vyy) / (d.time * w * h), 1e-9, "pressure.yy")
eq(type(stats.pressure.xy), "number", "pressure.xy")
assert(stats.pressure.xx > 0 and stats.pressure.yy > 0, "pressures are positive")
eq(sim:overlaps(), 0, "no overlaps after a run")
check_counts("after run")
check_particles("after run")

local c0 = sim:collisions()
stats = sim:run { collisions = 100 }
eq(stats.collisions, 100, "collisions = 100 runs 100 more")
eq(sim:collisions(), c0 + 100, "collisions are relative")

local time0 = sim:time()
stats = sim:run { time = 2.5 }
test.near_relative(stats.time, 2.5, 1e-9, "time = 2.5 runs 2.5 more")
test.near_relative(sim:time(), time0 + 2.5, 1e-9, "time is relative")

stats = sim:run { per_particle = 0 }
eq(stats.collisions, 0, "an empty run")
eq(stats.time, 0, "an empty run takes no time")
eq(stats.pressure.xx, 0, "pressure of an empty run is 0")

-- every and call: chunks in the unit of the run, the last one cut short.
local calls, seen = 0, {}
time0 = sim:time()
stats = sim:run { time = 1, every = 0.3, call = function(s)
  eq(s, sim, "call gets the sim")
  calls = calls + 1
  seen[calls] = s:time() - time0
end }
eq(calls, 4, "time = 1, every = 0.3: four chunks")
test.near_relative(seen[1], 0.3, 1e-9, "first chunk")
test.near_relative(seen[3], 0.9, 1e-9, "third chunk")
test.near_relative(seen[4], 1, 1e-9, "last chunk ends the run")
test.near_relative(stats.time, 1, 1e-9, "the chunks add up")

calls, c0 = 0, sim:collisions()
stats = sim:run { collisions = 10, every = 3, call = function(s)
  calls = calls + 1
  seen[calls] = s:collisions() - c0
end }
eq(calls, 4, "collisions = 10, every = 3: four chunks")
eq(seen[1], 3, "chunk 1 at 3 collisions")
eq(seen[3], 9, "chunk 3 at 9 collisions")
eq(seen[4], 10, "chunk 4 at 10 collisions")
eq(stats.collisions, 10, "chunked run total")

calls = 0
stats = sim:run { per_particle = 1, every = 0.5, call = function() calls = calls + 1 end }
eq(calls, 2, "per_particle = 1, every = 0.5: two chunks")
eq(stats.collisions, math.ceil(N / 2), "per_particle = 1 in chunks")

-- ** add, remove, set *****************************************************

local before = sim:counts()
eq(sim:add { species = "light", count = 10 }, 10, "add returns how many")
eq(sim:count(), N + 10, "add 10")
eq(sim:species()[2].count, N2 + 10, "add counts the species")
check_counts("after add")

eq(sim:add { species = "heavy", count = 5, compartment = 2, temperature = 1 }, 5, "add in compartment 2")
local after = sim:counts()
eq(after[2].heavy, before[2].heavy + 5, "add in compartment 2 lands there")
eq(sim:overlaps(), 0, "added particles do not overlap")

eq(sim:remove { species = "light", count = 10 }, 10, "remove returns how many")
eq(sim:count(), N + 5, "remove 10")
eq(sim:species()[2].count, N2, "remove counts the species")
check_counts("after remove")

local in2 = sim:counts()[2].total
eq(sim:remove { compartment = 2 }, in2, "remove a whole compartment")
eq(sim:counts()[2].total, 0, "compartment 2 is empty")
eq(sim:count(), N + 5 - in2, "remove{compartment} count")
eq(sim:add { species = "heavy", count = in2, compartment = 2 }, in2, "refill compartment 2")
check_particles("after add and remove")

sim:set { restitution = 0.8 }
for a = 1, 2 do
  for b = 1, 2 do eq(sim:restitution()[a][b], 0.8, "set{restitution} reads back") end
end
sim:set { restitution = { { 1, 0.5 }, { 0.5, 0.7 } } }
eq(sim:restitution()[2][1], 0.5, "set{restitution = matrix} reads back")
sim:set { walls = { top = "elastic" } }
eq(sim:walls().top, "elastic", "set{walls} changes the side given")
eq(sim:walls().bottom.sawtooth, 1, "set{walls} keeps the sides not given")
sim:set { tc = 1e-3 }
eq(sim:tc(), 1e-3, "set{tc} reads back")
sim:set { separators = {} }
eq(#sim:separators(), 0, "set{separators = {}} removes them")
eq(#sim:counts(), 1, "one compartment without separators")
check_counts("without separators")
sim:set { separators = { { x = 0.5, from = 0.9, to = 1 } } }
eq(#sim:separators(), 1, "set{separators} installs them")
sim:run { collisions = 50 }
eq(sim:overlaps(), 0, "no overlaps after the changes and a run")

-- ** A box given directly, periodic sides, life cycle **********************

do
  local box <close> = demon.new {
    species = { { name = "disk", count = 30 } },
    width = 20, height = 10,
    walls = { left = "periodic", right = "periodic", bottom = "periodic", top = "periodic" },
    restitution = 0.7,
  }
  local bw, bh = box:box()
  eq(bw, 20, "width given")
  eq(bh, 10, "height given")
  eq(box:walls().left, "periodic", "periodic read back")
  local px, py = box:momentum()
  local e = box:energy()
  box:run { collisions = 200 }
  local qx, qy = box:momentum()
  test.near_relative(qx, px, 1e-9 * (1 + e), "momentum is conserved with periodic sides")
  test.near_relative(qy, py, 1e-9 * (1 + e), "momentum is conserved with periodic sides")
  eq(box:add { count = 3 }, 3, "add needs no species when there is one")
  local ok, err = pcall(box.asymmetry, box)
  assert(not ok and err:match("2 compartments"), "asymmetry needs two compartments: " .. tostring(err))
end

-- ** The TC model, advised (src/engine/tc.c) ******************************
-- The mean free time is N t / (2 C), the crossing time before any
-- collision (a grain at the rms speed across the largest diameter); the
-- advice is 1 % of it with TC off, ten times tc with TC on, never beyond
-- 10 % unless tc already is (docs/lua-api.md).
do
  local g <close> = demon.new { species = { { name = "a", count = 30, diameter = 0.5 },
                                            { name = "b", count = 30, diameter = 1, mass = 2 } },
                                packing = 0.05, restitution = 0.9, seed = 3 }
  local mass = 30 * 1 + 30 * 2
  test.near_relative(g:mean_free_time(), 1 / math.sqrt(2 * g:energy() / mass), 1e-12,
                     "before any collision: the crossing time of the largest diameter")
  g:run { collisions = 300 }
  local tau = g:count() * g:time() / (2.0 * g:collisions())
  eq(g:mean_free_time(), tau, "mean_free_time is N t / (2 C)")
  eq(g:advised_tc(), 0.01 * tau, "with TC off: 1 % of the mean free time")
  eq(g:advised_tc(2 * tau), 0.02 * tau, "or of the tau given")
  g:set { tc = g:advised_tc() }
  test.near_relative(g:advised_tc(), 0.1 * tau, 1e-15, "with that on: ten times as much")
  g:set { tc = 0.1 * tau }
  eq(g:advised_tc(), 0.1 * tau, "but never beyond 10 % of tau")
  g:set { tc = 0.3 * tau }
  eq(g:advised_tc(), 0.3 * tau, "unless tc already is")
  test.fails("sim:advised_tc: expected a number > 0, got %-1", g.advised_tc, g, -1)
end

sim:close()
eq(tostring(sim), "demon.sim (closed)", "tostring of a closed sim")
local ok, err = pcall(sim.count, sim)
assert(not ok and err:match("closed"), "a closed sim refuses methods: " .. tostring(err))
sim:close()   -- closing twice is harmless

test.done()
