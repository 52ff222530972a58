-- SPDX-License-Identifier: GPL-3.0-or-later
-- gravity_flux.lua — the flux picture of demon.gravity_flux: fits, fixed
-- points, van der Weele's k-compartment model, and the lone-grain guard.
--
--  - The fit recovers a and p from tallies drawn from A n^p exp(-a n^2)
--    (Poisson departures, a fixed seed), within four of its own errors.
--  - Two compartments: the fixed points of F(n) = F(N - n) solve Eggers'
--    equation 2 ln(x/(1-x)) = B (2x - 1); the pitchfork sits at B = 4.
--  - k compartments in a row: the uniform state loses stability at
--    B = k^2 exactly; a cluster survives to a smaller B (the hysteresis).
--  - A grain alone on a saw-tooth floor gains 2 m v0 (v0 + |v_y|) at every
--    bounce and loses nothing: its energy grows by energy_in exactly and at
--    least by 2 m v0^2 a bounce (the runaway the guard is for); with the
--    guard it never keeps the energy to reach the ceiling, and the balance
--    d(KE + PE) = in - lost + the guard's changes closes to round-off.

local walls = require "demon.gravity_walls"
local flux = require "demon.gravity_flux"

local test = require "testlib"
local check = test.check

-- ** The fit ******************************************************************

do
  -- Poisson draws by inversion with a fixed generator (Lua's own, seeded)
  math.randomseed(12345)
  local function poisson(mu)
    if mu > 50 then                              -- normal approximation
      local u1, u2 = math.random(), math.random()
      return math.max(0, math.floor(mu + math.sqrt(mu) * math.sqrt(-2 * math.log(u1)) * math.cos(2 * math.pi * u2) + 0.5))
    end
    local L, k, p = math.exp(-mu), 0, 1
    repeat k = k + 1; p = p * math.random() until p <= L
    return k - 1
  end
  local N, A, a, p = 100, 0.02, 3e-4, 2
  local time, out = {}, {}
  for n = 0, N do
    time[n + 1] = 500
    out[n + 1] = n > 0 and poisson(500 * A * n ^ p * math.exp(-a * n * n)) or 0
  end
  local f2 = assert(flux.fit(time, out, { N = N, p = 2 }))
  check(math.abs(f2.a - a) < 4 * f2.a_err, "fit with p = 2: a = %.4g +- %.2g, drawn with %.4g", f2.a, f2.a_err, a)
  check(math.abs(f2.B - a * N * N) < 4 * f2.B_err, "B = a N^2: %.3f +- %.3f", f2.B, f2.B_err)
  local fp = assert(flux.fit(time, out, { N = N }))
  check(math.abs(fp.p - p) < 4 * fp.p_err, "free fit: p = %.3f +- %.3f, drawn with 2", fp.p, fp.p_err)
  check(math.abs(fp.a - a) < 4 * fp.a_err, "free fit: a = %.4g +- %.2g", fp.a, fp.a_err)
  local fs = assert(flux.fit(time, out, { a = 0, nmin = 45, nmax = 55 }))
  -- the local slope at n = 50: d ln F / d ln n = p - 2 a n^2
  check(math.abs(fs.p - (p - 2 * a * 2500)) < 4 * fs.p_err + 0.02, "local slope at 50: %.3f +- %.3f, expected %.3f",
    fs.p, fs.p_err, p - 2 * a * 2500)
  check(flux.fit({ 1, 1 }, { 0, 10 }, {}) == nil, "too few points: no fit")
end

-- ** Two compartments: Eggers' pitchfork ********************************************

do
  local N = 1                     -- in fractions: F(x) = x^2 exp(-B x^2)
  for _, B in ipairs{ 2, 3.9, 4.1, 6, 10 } do
    local roots = flux.fixed_points(function(x) return x * x * math.exp(-B * x * x) end, N)
    local stable_asym = 0
    for _, r in ipairs(roots) do
      local x = r.n
      local lhs, rhs = 2 * math.log(x / (1 - x)), B * (2 * x - 1)
      check(math.abs(lhs - rhs) < 1e-9, "B = %g: root x = %.12g leaves %.3g in Eggers' equation", B, x, lhs - rhs)
      if math.abs(r.eps) < 1e-9 then
        check(r.stable == (B < 4), "B = %g: the symmetric state is %s", B, r.stable and "stable" or "unstable")
      elseif r.stable then stable_asym = stable_asym + 1 end
    end
    check((B < 4 and #roots == 1) or (B > 4 and #roots == 3 and stable_asym == 2),
      "B = %g: %d fixed points (%d stable asymmetric)", B, #roots, stable_asym)
  end
  -- the model followed in time gives the same pitchfork
  local h = flux.hysteresis{ k = 2, B = { 3.9, 4.1, 6 } }
  check(math.abs(h[1].max - 0.5) < 1e-6, "k = 2, B = 3.9: stays symmetric (%.6f)", h[1].max)
  check(h[2].max > 0.52, "k = 2, B = 4.1: leaves the symmetric state (%.4f)", h[2].max)
  local six = flux.fixed_points(function(x) return x * x * math.exp(-6 * x * x) end, 1)
  check(math.abs(h[3].max - six[3].n) < 1e-6, "k = 2, B = 6: relaxes onto the fixed point %.6f (%.6f)", six[3].n, h[3].max)
end

-- ** k compartments: the uniform state at B = k^2, the cluster below it ******

do
  local k = 5
  local below = flux.hysteresis{ k = k, B = { 24.5 } }
  check(math.abs(below[1].max - 0.2) < 1e-6, "k = 5, B = 24.5: uniform stays (%.6f)", below[1].max)
  local above = flux.hysteresis{ k = k, B = { 25.5 } }
  check(above[1].max > 0.5, "k = 5, B = 25.5: uniform clusters (%.4f)", above[1].max)
  local cl = flux.hysteresis{ k = k, B = { 12 }, start = "cluster" }
  check(cl[1].max > 0.9, "k = 5, B = 12: a cluster survives, with %.4f", cl[1].max)
  local gone = flux.hysteresis{ k = k, B = { 7 }, start = "cluster" }
  check(math.abs(gone[1].max - 0.2) < 1e-3, "k = 5, B = 7: the cluster spreads out (%.4f)", gone[1].max)
  -- the cluster's steady state: all fluxes equal
  local x = cl[1].x
  local F = function(y) return y * y * math.exp(-12 * y * y) end
  for j = 2, k do
    check(math.abs(F(x[j]) - F(x[3])) < 1e-6 * F(x[3]), "cluster at B = 12: equal fluxes (%d)", j)
  end
end

-- ** The lone grain on a saw-tooth floor ****************************************

local function lone(seed)
  return demon.new{
    species = { { name = "a", count = 0 } }, width = 40, height = 50, gravity = 1,
    restitution = 0.8, walls = { bottom = { sawtooth = 1 } }, separators = walls.wall{ x = 0.5 }, seed = seed,
  }
end

do
  local sim = lone(1)
  sim:add{ count = 1, compartment = 2, temperature = 1 }
  local e0 = sim:energy() + sim:potential_energy()
  sim:run{ time = 400 }
  local t = sim:totals()
  local e = sim:energy() + sim:potential_energy()
  check(math.abs(e - e0 - t.energy_in) < 1e-9 * e, "alone: energy grows by energy_in (%.10g vs %.10g)", e - e0, t.energy_in)
  check(e - e0 >= 2 * t.hits.bottom * (1 - 1e-12), "alone: at least 2 m v0^2 a bounce (%.6g over %d bounces)",
    e - e0, t.hits.bottom)
  check(e > 1 * 50, "alone: after 400 time units it has the energy to reach the ceiling (E = %.4g)", e)
end

do
  local sim = lone(2)
  sim:add{ count = 1, compartment = 2, temperature = 1 }
  sim:add{ count = 20, compartment = 1, temperature = 1 }   -- not alone: never kicked
  local guard = flux.guard(sim, { temperature = 1 })
  local e0 = sim:energy() + sim:potential_energy()
  local t0 = sim:totals()
  local worst = 0
  sim:run{ time = 4000, every = 1, call = function(s)
    guard:check()
    local p = s:particles()
    for i = 1, #p.x do
      if p.compartment[i] == 2 then
        worst = math.max(worst, 0.5 * (p.vx[i] ^ 2 + p.vy[i] ^ 2) + p.y[i])
      end
    end
    check(s:counts()[1].total == 20 and s:counts()[2].total == 1, "the guard keeps the populations")
  end }
  check(guard.kicks > 5, "the lone grain is re-drawn (%d times)", guard.kicks)
  check(worst <= 50, "after every check the lone grain is below the ceiling's energy (worst %.4g)", worst)
  local t = sim:totals()
  local de = sim:energy() + sim:potential_energy() - e0
  local want = (t.energy_in - t0.energy_in) - (t.energy_lost - t0.energy_lost) + guard.energy
  check(math.abs(de - want) < 1e-10 * (e0 + t.energy_in), "balance with the guard: %.12g vs %.12g", de, want)
end

test.done()
