-- SPDX-License-Identifier: GPL-3.0-or-later
-- flux_map.lua — demon.flux on cases whose answers are known:
--  * the estimator and the fit on a synthetic run of a birth-death chain
--    with known rates F_k(a, b) = n_k exp(c0 + c1 a/s + c2 b/s): the map
--    pools both compartments exactly, the fitted coefficients fall within
--    4 standard errors of the true ones, and the departures are Poisson
--    about the fit (Pearson chi-square within 4 sigma of its dof); its
--    tallies balance (flux.tally_balance: every state entered is left,
--    but the first and the last), and one departure more does not;
--  * the flux balance of two identical species with Eggers' flux
--    F(n) = n exp(-n/n0): the symmetric state loses its stability at
--    N* = 2 n0 exactly, and past it the stable fixed point solves the
--    one-species balance F(x) = F(N - x) with eps1 = eps2.

local flux = require "demon.flux"

local test = require "testlib"
local check = test.check

-- ** A synthetic run with known rates ***************************************

local N1, N2, s = 24, 24, 24
local truth = { { 0.0, -0.8, -0.4 }, { 0.5, -0.3, -0.9 } }
local function true_rate(k, a, b)
  local n = k == 1 and a or b
  local c = truth[k]
  return n * math.exp(c[1] + c[2] * a / s + c[3] * b / s)
end

-- Gillespie's algorithm on the left compartment's state (i, j), tallying
-- like the engine: time at each state and departures from each side.
math.randomseed(20261216)
local rec = { N1 = N1, N2 = N2, n1 = {}, n2 = {}, time = {}, out_left_1 = {}, out_left_2 = {},
              out_right_1 = {}, out_right_2 = {} }
local row = {}
local function row_of(i, j)
  local k = i * (N2 + 1) + j
  if not row[k] then
    local r = #rec.n1 + 1
    row[k] = r
    rec.n1[r], rec.n2[r], rec.time[r] = i, j, 0
    rec.out_left_1[r], rec.out_left_2[r], rec.out_right_1[r], rec.out_right_2[r] = 0, 0, 0, 0
  end
  return row[k]
end
local i, j, total_time, events = N1 // 2, N2 // 2, 0, 0
local departures = { 0, 0 }
while events < 300000 do
  local rates = { true_rate(1, i, j), true_rate(2, i, j),                        -- left loses
                  true_rate(1, N1 - i, N2 - j), true_rate(2, N1 - i, N2 - j) }   -- right loses
  local sum = rates[1] + rates[2] + rates[3] + rates[4]
  local dt = -math.log(1 - math.random()) / sum
  local r = row_of(i, j)
  rec.time[r] = rec.time[r] + dt
  total_time = total_time + dt
  local u, which = math.random() * sum, 4
  for q = 1, 3 do
    if u < rates[q] then which = q break end
    u = u - rates[q]
  end
  if which == 1 then rec.out_left_1[r] = rec.out_left_1[r] + 1; i = i - 1
  elseif which == 2 then rec.out_left_2[r] = rec.out_left_2[r] + 1; j = j - 1
  elseif which == 3 then rec.out_right_1[r] = rec.out_right_1[r] + 1; i = i + 1
  else rec.out_right_2[r] = rec.out_right_2[r] + 1; j = j + 1 end
  departures[which <= 2 and which or which - 2] = departures[which <= 2 and which or which - 2] + 1
  events = events + 1
end

row_of(i, j)                 -- the last state, entered and never left (time 0)

-- the tallies balance, as any run's do: every state entered is left, but
-- the first (left, never entered) and the last (entered, never left)
local start_row = row_of(N1 // 2, N2 // 2)
local unbalanced, states = flux.tally_balance(rec)
local moved = (i ~= N1 // 2 or j ~= N2 // 2)
check(unbalanced == (moved and 2 or 0) and states == (moved and 2 or 0),
      "tally balance: sum |arrivals - exits| = %d over %d states, expected %d", unbalanced, states, moved and 2 or 0)
-- and a tally that lost one departure does not
rec.out_left_1[start_row] = rec.out_left_1[start_row] + 1
check(flux.tally_balance(rec) > 2, "tally balance: a departure added from nowhere was not seen")
rec.out_left_1[start_row] = rec.out_left_1[start_row] - 1

local map = flux.map { rec }
-- pooling is exact: both compartments' times and every departure
local sum_t, sum1, sum2 = 0, 0, 0
for q = 1, #map.a do sum_t, sum1, sum2 = sum_t + map.time[q], sum1 + map.out1[q], sum2 + map.out2[q] end
check(math.abs(sum_t - 2 * total_time) <= 1e-9 * total_time, "map time %.17g, expected 2 x %.17g", sum_t, total_time)
check(sum1 == departures[1] and sum2 == departures[2], "map departures %d %d, expected %d %d",
      sum1, sum2, departures[1], departures[2])
-- the state (a, b) of one compartment is (N1 - a, N2 - b) of the other:
-- the map holds both, with equal times
for q = 1, #map.a do
  local m = map.index[(N1 - map.a[q]) * 1048576 + (N2 - map.b[q])]
  check(m and math.abs(map.time[m] - map.time[q]) <= 1e-12 * total_time,
        "state (%d, %d) and its mirror differ in time", map.a[q], map.b[q])
end

for k = 1, 2 do
  local f = flux.fit(map, k, { degree = 1, scale = s })
  for c = 1, 3 do
    local err = math.sqrt(f.cov[c][c])
    check(math.abs(f.c[c] - truth[k][c]) <= 4 * err,
          "species %d coefficient %d: %.5f, true %.5f +- %.5f", k, c, f.c[c], truth[k][c], err)
  end
  local z = (f.chisq - f.dof) / math.sqrt(2 * f.dof)
  check(math.abs(z) < 4, "species %d: Pearson chi2 %.1f for %d dof (z = %.2f)", k, f.chisq, f.dof, z)
  print(string.format("species %d: c = %.4f %.4f %.4f (true %.1f %.1f %.1f), chi2 = %.1f / %d dof, %d states",
                      k, f.c[1], f.c[2], f.c[3], truth[k][1], truth[k][2], truth[k][3], f.chisq, f.dof, f.states))
  -- the analytic gradient against a centred difference
  local a, b, h = 9.3, 14.7, 1e-5
  local ga, gb = f.grad(a, b)
  local na = (f.rate(a + h, b) - f.rate(a - h, b)) / (2 * h)
  local nb = (f.rate(a, b + h) - f.rate(a, b - h)) / (2 * h)
  check(math.abs(ga - na) <= 1e-6 * math.abs(na) + 1e-9 and math.abs(gb - nb) <= 1e-6 * math.abs(nb) + 1e-9,
        "species %d: gradient %.9g %.9g, differences %.9g %.9g", k, ga, gb, na, nb)
end
-- the fit refuses a map with too few states
check(not pcall(flux.fit, flux.map {}, 1), "fit of an empty map should fail")

-- ** Eggers' flux, two identical species ****************************************

local n0 = 100
local function eggers(k)
  return {
    rate = function(a, b) local n = k == 1 and a or b; return n * math.exp(-(a + b) / n0) end,
    grad = function(a, b)
      local n, g = k == 1 and a or b, math.exp(-(a + b) / n0)
      local Fa, Fb = -n * g / n0, -n * g / n0
      if k == 1 then Fa = Fa + g else Fb = Fb + g end
      return Fa, Fb
    end,
  }
end
local E1, E2 = eggers(1), eggers(2)
for _, N in ipairs { 190, 199, 201, 210 } do
  local sym = flux.balance(E1, E2, N / 2, N / 2).symmetric()
  check(sym.stable == (N < 2 * n0), "N = %d: symmetric growth %.3g, stable expected %s", N, sym.growth,
        tostring(N < 2 * n0))
end
check(#flux.balance(E1, E2, 95, 95).fixed_points() == 0, "N = 190: no asymmetric fixed point expected")
for _, N in ipairs { 250, 300, 400 } do
  -- the one-species balance x e^{-x/n0} = (N - x) e^{-(N - x)/n0}, x < N/2, by bisection
  local lo, hi = 1e-9, N / 2 - 1e-9
  local function D(x) return x * math.exp(-x / n0) - (N - x) * math.exp(-(N - x) / n0) end
  for _ = 1, 200 do
    local mid = (lo + hi) / 2
    if (D(mid) > 0) == (D(lo) > 0) then lo = mid else hi = mid end
  end
  local x = (lo + hi) / 2
  local fps = flux.balance(E1, E2, N / 2, N / 2).fixed_points()
  local stable = {}
  for _, f in ipairs(fps) do if f.stable then stable[#stable + 1] = f end end
  check(#stable == 1, "N = %d: %d stable asymmetric fixed points, expected 1", N, #stable)
  local f = stable[1]
  if f then
    check(math.abs(f.a + f.b - x) < 1e-6 * N, "N = %d: a + b = %.9f, expected %.9f", N, f.a + f.b, x)
    check(math.abs(f.eps1 - f.eps2) < 1e-9, "N = %d: eps1 %.9f != eps2 %.9f", N, f.eps1, f.eps2)
  end
end

-- ** The chain's rates ********************************************************
local r = flux.rates(E1, E2, 3, 2)
check(#r.up1 == 12 and r.up1[3 * 3 + 0 + 1] == 0 and r.down1[0 * 3 + 1 + 1] == 0 and
      r.up2[0 * 3 + 2 + 1] == 0 and r.down2[2 * 3 + 0 + 1] == 0, "rates off the lattice must be 0")
check(math.abs(r.down1[2 * 3 + 1 + 1] - E1.rate(2, 1)) < 1e-15 and
      math.abs(r.up2[2 * 3 + 1 + 1] - E2.rate(1, 1)) < 1e-15, "rates: the wrong compartment's flux")

test.done()
