-- SPDX-License-Identifier: GPL-3.0-or-later
-- The Maxwell demon for a class: a granular mixture shaken in a box split
-- by a wall with an opening at the bottom, small enough to start symmetric.
-- Made for `demon watch` (docs/classroom.md is the lesson plan):
--
--   demon watch scenarios/classroom.lua [N] [seed]
--
-- N grains (default 260: half heavy, mass 3, half light, mass 1, all of
-- diameter 1) in an 80 x 80 box, restitution 0.9, floor and ceiling
-- saw-tooth walls at v0 = 1, the wall at x = 40 from y0 = 0.4 L up to the
-- ceiling.  Below N ~ 350 both sides hold as many grains; above, one side
-- becomes dense and cold.  Watch draws each grain as a character (or, on
-- a small terminal, the box shaded by density; v switches), so the class
-- sees from the back which side fills up.
--
-- Keys of its own (besides watch's: + adds 10% of each species, h closes
-- the opening, a/A change the restitution, ...):
--   g  add grains (5% of each species at a time) until the symmetry breaks
--   i  isolate the dense compartment (close the opening) and say which it is

-- Its two numbers are checked (demon.args): a word that is not one is
-- refused — under demon watch shown on the screen, with r to run again —
-- never taken for the default; --help lists them.
local args = require "demon.args"
local o = args.parse(arg, {
  about = "The Maxwell demon for a class, made for demon watch (docs/classroom.md): start symmetric, add grains (g) until one side fills up.",
  positional = {
    { "N", 260, "the number of grains (half heavy, mass 3; half light, mass 1)", args.whole(2) },
    { "seed", 1, "the seed", args.whole(0) },
  },
  cost = "none to speak of: it runs as long as the view watches it",
})
local N, seed = o.N, o.seed

local sim = demon.new{
  species = {
    { name = "heavy", mass = 3, diameter = 1, count = N // 2 },
    { name = "light", mass = 1, diameter = 1, count = N - N // 2 },
  },
  width = 80, height = 80,
  restitution = 0.9,
  walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },
  separators = { { x = 0.5, from = 0.4, to = 1.0 } },
  seed = seed,
}

local BROKEN = 0.15        -- |eps| above this: one side clearly fuller
local SHARE = 0.8          -- ... in this share of the samples
local WINDOW = 600         -- ... of this many collisions per particle

-- Both sides, the dense one first, a line each (watch shows the first
-- line of a message as its headline, the rest as its detail under it).
local function sides(s)
  local c, T = s:counts(), s:temperatures()
  local dense = c[1].total >= c[2].total and 1 or 2
  local names = { "left", "right" }
  local function line(k, what)
    return string.format("  %s side (%s): %d grains, %d heavy and %d light, T=%.2f",
      names[k], what, c[k].total, c[k].heavy, c[k].light, T[k].total)
  end
  return line(dense, "dense") .. "\n" .. line(3 - dense, "dilute")
end

-- g: a coroutine (watch resumes it as the simulation goes on).  Watch for
-- WINDOW collisions per particle; if |eps| has not been above BROKEN in
-- SHARE of them, add 5% of each species and watch again.  Each stage says
-- what it just did and what it waits for, in the message line.
local STEP = 20

local function add_five_percent(s)
  local added = 0
  for _, sp in ipairs(s:species()) do
    local n = math.max(1, math.floor(0.05 * sp.count + 0.5))
    s:add{ species = sp.name, count = n }
    added = added + n
  end
  return added
end

-- One stage: WINDOW collisions per particle, |eps| sampled every STEP.
-- Broken once |eps| > BROKEN in SHARE of the last WINDOW's samples: at
-- 380 grains one side is fuller 90-100% of the time, at 346 (a system
-- that cannot decide, swinging from side to side) 15-55%, so a swing
-- is never announced as a break that the class then sees undone
-- (issue 23).  Returns eps if the symmetry broke, else nil.
local function watch_stage(s)
  local above, n, note, said = {}, WINDOW // STEP, nil, false
  for k = 1, n do
    coroutine.yield(STEP, note)                  -- let STEP collisions per particle pass
    note = nil
    local eps = s:asymmetry()
    above[k] = math.abs(eps) > BROKEN and 1 or 0
    local count = 0
    for i = 1, k do count = count + above[i] end
    if count >= SHARE * n then return eps, count / n end
    if above[k] == 1 and not said then
      note = string.format("|ε| = %.2f > %.2f: one side fuller; broken if so %d%% of %d coll/part",
        math.abs(eps), BROKEN, math.floor(100 * SHARE + 0.5), WINDOW)
      said = true
    end
  end
end

local function grow(s)
  coroutine.yield(0, string.format("watching ε for %d coll/part at N=%d: broken if |ε| > %.2f %d%% of it",
    WINDOW, s:count(), BROKEN, math.floor(100 * SHARE + 0.5)))
  while true do
    local eps, share = watch_stage(s)
    if eps then
      return string.format("symmetry broken at N=%d: |ε| > %.2f for %d%% of %d coll/part (ε=%+.2f)\n%s",
        s:count(), BROKEN, math.floor(100 * share + 0.5), WINDOW, eps, sides(s))
    end
    local added = add_five_percent(s)
    coroutine.yield(0, string.format("still symmetric: added %d grains (N = %d); watching %d coll/part",
      added, s:count(), WINDOW))
  end
end

-- i: close the opening, waiting (a frame at a time) while grains are in the way.
local function isolate(s)
  local closed = { { x = 0.5, from = 0, to = 1 } }
  while not pcall(s.set, s, { separators = closed }) do
    coroutine.yield(nil, "closing the opening when the way is clear...")
  end
  return "isolated the dense side: no grain can change sides now\n" .. sides(s)
end

return {
  sim = sim,
  title = "Maxwell's demon for a class",
  -- the line for the class, under the title (at most 80 columns)
  caption = "ε is 0 when both sides hold as many grains. Add grains: see one side fill up.",
  keys = {
    g = { help = "add grains (5% at a time) until the symmetry breaks", label = "Grow", fn = grow },
    i = { help = "isolate the dense compartment (close the opening)", label = "Isolate", fn = isolate },
  },
}
