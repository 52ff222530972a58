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

local N    = tonumber(arg[1]) or 260
local seed = tonumber(arg[2]) or 1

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
local HOLD = 200           -- ... for this many collisions per particle in a row

-- Both sides, the dense one first, a line each (watch shows the first
-- line of a message in the status line, the rest in the pane above).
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
-- 400 collisions per particle; if |eps| has not stayed above BROKEN for
-- HOLD of them, add 5% of each species and watch again.
local function grow(s)
  while true do
    local held = 0
    for _ = 1, 20 do
      coroutine.yield(20)                        -- let 20 collisions per particle pass
      local eps = s:asymmetry()
      held = math.abs(eps) > BROKEN and held + 20 or 0
      if held >= HOLD then
        return string.format("symmetry broken at N=%d (eps=%+.2f)\n%s", s:count(), eps, sides(s))
      end
    end
    for _, sp in ipairs(s:species()) do
      s:add{ species = sp.name, count = math.max(1, math.floor(0.05 * sp.count + 0.5)) }
    end
    coroutine.yield(0, string.format("still symmetric: added 5%% of each species, N=%d", s:count()))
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
