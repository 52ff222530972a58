-- SPDX-License-Identifier: GPL-3.0-or-later
-- long_run.lua — does a run of 10^9 collisions in the paper's set-up stay
-- exact?  Not part of CTest (it takes about half an hour); run it by hand:
--
--   demon tests/long/long_run.lua [collisions] [check_every] [N] [checkpoint]
--
-- Defaults: 1e9 collisions, a check every 1e7, N = 1000.  With a
-- checkpoint file, the run saves it at every check and, when started again
-- with the same arguments, resumes from it (so a killed run loses at most
-- one interval).
--
-- The set-up is scenarios/maxwell_demon.lua's: equal numbers of heavy
-- (m = 3) and light (m = 1) disks of diameter 1, packing 0.015 in a square
-- box, alpha = 0.9, saw-tooth floor and ceiling (v0 = 1), a separator at
-- x = S/2 from 0.4 L to the ceiling.
--
-- At every check, two laws:
--
--  * No overlap has grown.  The deepest overlap of any pair of disks, and
--    of any disk into a side of the box, measured directly from the
--    positions (all N(N-1)/2 pairs), stays below the round-off of a
--    position: 1e3 ulp of the box size, relative to the diameter.  The
--    engine's own count (sim:overlaps(), which includes the separator)
--    must be 0.
--
--  * The energy balance closes: E(t) - E(0) = injected - dissipated, to
--    round-off.  Each of the n events (n = sim:events()) adds one rounded
--    term to a running sum of size at most S = E(0) + injected +
--    dissipated, an error of at most u S (u = 2^-53) of random sign; their
--    sum has a standard deviation of at most sqrt(n) u S.  The residual
--    must stay below 100 of those standard deviations, a bound correct
--    code cannot reach but a single lost or doubled event (an error of
--    about one temperature, ~S / n) exceeds.
--
-- Prints one line per check and, at the end, "long run: PASS" or fails with
-- an error (exit status 1) at the first check that breaks a law.

local total = tonumber(arg[1]) or 1e9
local every = tonumber(arg[2]) or 1e7
local N = tonumber(arg[3]) or 1000
local checkpoint = arg[4]

local u = 2.0 ^ -53

local function new_sim()
  return demon.new {
    species = {
      { name = "heavy", mass = 3, diameter = 1, count = N // 2 },
      { name = "light", mass = 1, diameter = 1, count = N - N // 2 },
    },
    packing = 0.015, aspect = 1,
    restitution = 0.9,
    walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },
    separators = { { x = 0.5, from = 0.4, to = 1.0 } },
    seed = 1,
  }
end

-- E(0) is needed for the balance; a resumed run gets it from a fresh sim
-- made the same way (demon.new is deterministic).
local E0 = new_sim():energy()
local sim
if checkpoint and io.open(checkpoint, "rb") then
  sim = demon.load(checkpoint)
  print(string.format("# resumed from %s at %d collisions", checkpoint, sim:collisions()))
else
  sim = new_sim()
end

local width, height = sim:box()
local species = sim:species()
local diameter = species[1].diameter
local overlap_bound = 1e3 * math.max(width, height) * 2 * u / diameter

-- The deepest overlap, as a fraction of the diameter (negative: none at all,
-- the distance of the closest approach).  All disks have the same diameter.
local function deepest_overlap(s)
  local p = s:particles()
  local x, y, n = p.x, p.y, #p.x
  local r = diameter / 2
  local worst = -math.huge
  for i = 1, n do
    local xi, yi = x[i], y[i]
    local wall = math.max(r - xi, xi + r - width, r - yi, yi + r - height)
    if wall > worst then worst = wall end
    for j = i + 1, n do
      local dx, dy = x[j] - xi, y[j] - yi
      local d2 = dx * dx + dy * dy
      if d2 < diameter * diameter then
        local depth = diameter - math.sqrt(d2)
        if depth > worst then worst = depth end
      end
    end
  end
  return worst / diameter
end

local worst_overlap, worst_ratio = -math.huge, 0
local t0 = os.clock()

local function check(s)
  local t = s:totals()
  local E = s:energy()
  local scale = E0 + t.energy_in + t.energy_lost
  local residual = (E - E0) - (t.energy_in - t.energy_lost)
  local sigma = math.sqrt(math.max(t.events, 1)) * u * scale
  local ratio = math.abs(residual) / sigma
  local depth = deepest_overlap(s)
  local engine_overlaps = s:overlaps()
  worst_overlap = math.max(worst_overlap, depth)
  worst_ratio = math.max(worst_ratio, ratio)
  print(string.format("%12d coll  t %-12.6g  E %-10.6g  residual %+.3e (%.2f sigma, rel %.1e)"
                      .. "  overlap %+.2e  engine %d  %.0f s",
                      t.collisions, t.time, E, residual, ratio, math.abs(residual) / scale,
                      depth, engine_overlaps, os.clock() - t0))
  io.stdout:flush()
  if engine_overlaps ~= 0 then
    error(string.format("at %d collisions: sim:overlaps() = %d", t.collisions, engine_overlaps))
  end
  if depth > overlap_bound then
    error(string.format("at %d collisions: an overlap of %.3e diameters (bound %.3e)",
                        t.collisions, depth, overlap_bound))
  end
  if not (ratio <= 100) then
    error(string.format("at %d collisions: the energy balance is off by %.3e = %.1f sigma",
                        t.collisions, residual, ratio))
  end
  if checkpoint then s:save(checkpoint) end
end

print(string.format("# long run: N = %d, box %.2f x %.2f, %g collisions, a check every %g;"
                    .. " overlap bound %.2e diameters", N, width, height, total, every,
                    overlap_bound))
check(sim)
local left = total - sim:collisions()
if left > 0 then
  sim:run { collisions = math.tointeger(left), every = math.tointeger(every), call = check }
end
print(string.format("long run: PASS — %d collisions, %d events, t = %.6g; deepest overlap %.2e"
                    .. " diameters (bound %.2e), worst energy residual %.2f sigma; %.0f s",
                    sim:collisions(), sim:events(), sim:time(), worst_overlap, overlap_bound,
                    worst_ratio, os.clock() - t0))
