-- SPDX-License-Identifier: GPL-3.0-or-later
-- collapse.lua — inelastic collapse is detected, named with its remedy,
-- and the TC model removes it.
--
-- The set-up: 1000 disks at packing 0.5, alpha = 0.5, elastic walls, no
-- driving — a freely cooling dense gas, which collapses (McNamara &
-- Young): clusters form in which disks collide ever more often while the
-- clock stands still.
--
--  1. A run that waits for 10^7 collisions stops with "inelastic
--     collapse", naming the remedy (the TC model, tc), well before; the
--     sim is still usable where it stopped, with no overlap.
--  2. With the guard off (sim:set{ collapse_guard = false }), the same
--     trajectory goes on colliding past that point while the clock has
--     not moved: so it was a real collapse the guard saw, not a slow run.
--  3. A guard with a shorter window ({ events = 10^5 }) sees it too; a
--     window of one event is refused.
--  4. The TC model (tc = 1e-4, about 1% of the mean time between a
--     disk's collisions here) removes it: the same set-up runs through
--     twice the collisions at which the plain one collapsed, its clock
--     goes an order of magnitude past the time of the collapse, no overlap appears, and the
--     energy balance closes (no walls drive it: E - E0 = -dissipated, to
--     the round-off of n events, at most n u (E0 + dissipated)).
--  5. The guard's window belongs to the simulation, not to a run: the
--     frozen state of 2, loaded and run in chunks of 1, 10, 100 and 1000
--     collisions per particle (a call after each) or in one chunk, raises
--     the collapse error every time, within two windows of each other
--     (the error comes at the first window end after the freeze, and a
--     saved state resumes its window where it was); a healthy dense gas
--     run in the finest chunks, with a window shorter than the run,
--     never does.

local function cooling(extra)
  local c = { species = { { name = "disk", count = 1000 } }, packing = 0.5, restitution = 0.5, seed = 1 }
  for k, v in pairs(extra or {}) do c[k] = v end
  return demon.new(c)
end

-- 1. detected, with its remedy
local sim = cooling()
local ok, err = pcall(sim.run, sim, { collisions = 10000000 })
assert(not ok, "the dense cooling gas must collapse")
assert(err:match("sim:run: inelastic collapse") and err:match("TC model") and err:match("tc ="),
       "the message names the collapse and the remedy: " .. err)
local collapse_collisions, collapse_time, collapse_events = sim:collisions(), sim:time(), sim:events()
assert(collapse_collisions < 10000000, "stopped early")
assert(sim:overlaps() == 0, "no overlap at the collapse")
local stats = sim:run { time = 0 }                   -- still usable
assert(stats.collisions == 0)

-- 2. the guard off: the same trajectory, colliding on with the clock stopped
local off = cooling()
off:set { collapse_guard = false }
off:run { collisions = collapse_collisions + 200000 }
assert(off:collisions() == collapse_collisions + 200000)
assert(off:time() - collapse_time <= 1e-6 * collapse_time,
       string.format("the clock stood still: %.17g after %.17g", off:time(), collapse_time))

-- 3. a shorter window sees it too; bad guards are refused
local short = cooling()
short:set { collapse_guard = { events = 100000 } }
ok, err = pcall(short.run, short, { collisions = 10000000 })
assert(not ok and err:match("inelastic collapse: 100000 events"), tostring(err))
assert(short:events() <= collapse_events + 100000,
       string.format("the shorter window fires no later: %d vs %d", short:events(), collapse_events))
ok, err = pcall(short.set, short, { collapse_guard = { events = 0 } })
assert(not ok and err:match("collapse_guard%.events: expected an integer >= 1"), tostring(err))
ok, err = pcall(short.set, short, { collapse_guard = { fraction = -1 } })
assert(not ok and err:match("collapse_guard%.fraction"), tostring(err))
ok, err = pcall(short.set, short, { collapse_guard = { event = 10 } })
assert(not ok and err:match("unknown key 'event'"), tostring(err))
ok, err = pcall(short.set, short, { collapse_guard = 3 })
assert(not ok and err:match("collapse_guard: expected false, true or a table"), tostring(err))

-- 4. the TC model removes it
local tc = cooling { tc = 1e-4 }
local E0 = tc:energy()
local run = tc:run { collisions = 2 * collapse_collisions }
assert(run.collisions == 2 * collapse_collisions)
-- (a collapsed run's clock stays at the collapse time, a ratio of 1; a
-- cooling gas that goes on has its clock grow exponentially with the
-- collisions, as Haff's law T ~ t^-2 gives a collision count ~ ln t.  The
-- TC run got 113 times past it with the particles numbered along the rows
-- of cells and 87 times with them along the Z curve (in a collapse events
-- fall at the same instant, and ties go by number, so the collapse comes
-- at another time): an order of magnitude tells the two cases apart with
-- room on both sides)
assert(tc:time() > 10 * collapse_time,
       string.format("the clock goes on: t = %g, the collapse was at %g", tc:time(), collapse_time))
assert(tc:overlaps() == 0, "no overlap with the TC model")
-- Each event adds one rounded term to running sums of size at most
-- S = E0 + dissipated: n events can be off by at most n u S (u = 2^-53).
local residual = tc:energy() - E0 + run.energy_lost
local bound = run.events * 2.0 ^ -53 * (E0 + run.energy_lost)
assert(math.abs(residual) <= bound, string.format("energy balance: residual %.3e, bound %.3e", residual, bound))
assert(run.energy_in == 0)

-- 5. whatever the chunking
local frozen_file = os.tmpname()
local frozen = cooling()
frozen:set { collapse_guard = false }
frozen:run { collisions = collapse_collisions }
frozen:set { collapse_guard = true }        -- a new default window begins here
frozen:save(frozen_file)
local window = 10 * 1000 + 1000000            -- the default for N = 1000
local seen = {}
for _, every in ipairs { 1, 10, 100, 1000, false } do
  local s = demon.load(frozen_file)
  local e0, clock = os.clock(), s:time()
  local calls = 0
  local spec = { per_particle = 20000 }
  if every then
    spec.every = every
    spec.call = function() calls = calls + 1 end
  end
  ok, err = pcall(s.run, s, spec)
  local label = every and ("every = " .. every) or "one chunk"
  assert(not ok and tostring(err):match("inelastic collapse"),
         label .. ": the frozen state must raise the collapse error, got " .. tostring(err))
  assert(s:time() - clock <= 1e-6 * clock, label .. ": the clock was frozen")
  assert(not every or every >= 1000 or calls > 0, label .. ": it ran in chunks")
  seen[#seen + 1] = s:events()
  print(string.format("collapse guard, %s: raised after %d events (%d calls, %.2f s)",
                      label, s:events() - frozen:events(), calls, os.clock() - e0))
end
os.remove(frozen_file)
for k = 2, #seen do
  assert(math.abs(seen[k] - seen[1]) <= 2 * window,
         string.format("the error comes at about the same event: %d vs %d", seen[k], seen[1]))
  assert(seen[k] - frozen:events() <= 2 * window, "within two windows of the freeze")
end
local healthy = demon.new { species = { { name = "a", count = 200, mass = 3 }, { name = "b", count = 200 } },
                            packing = 0.3, restitution = 0.95, seed = 4,
                            walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } } }
healthy:set { collapse_guard = { events = 5000 } }
local chunks = 0
healthy:run { per_particle = 500, every = 0.5, call = function() chunks = chunks + 1 end }
assert(chunks == 1000 and healthy:events() > 20 * 5000,
       string.format("the healthy run spans many windows: %d events, %d chunks", healthy:events(), chunks))

print(string.format("collapse: at %d collisions (t = %.6g); with tc = 1e-4, %d collisions to t = %.6g",
                    collapse_collisions, collapse_time, tc:collisions(), tc:time()))
