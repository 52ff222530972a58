-- SPDX-License-Identifier: GPL-3.0-or-later
-- chain_exact.lua — the solver of demon.chain against chains whose answers
-- are known in closed form (issue 14 §4):
--   * Ehrenfest chains: the stationary law is Binomial(n, 1/2); two
--     independent ones, the product of binomials, also on windows (the
--     chain is reversible, so cutting it to a connected set keeps pi
--     proportional to the product: Kolmogorov's criterion);
--   * a double-well birth-death chain: the classical sums for the mean
--     first-passage time, up and down, and the residence times between
--     the two wells; the same chain with an independent second coordinate
--     gives the same times from every j.
--
-- Tolerances.  The solver never subtracts (src/analysis/chain.c), so each
-- number carries a relative error of at most a few roundings (1.1e-16)
-- per operation on its way: about n1 + n2 + m for pi(i, j) (m: the width
-- of a layer), so 1e-12 covers every chain here with a margin of 10.
-- The references are computed here in double precision, with sums of
-- logarithms of the same length, whose error is of the same order.

local chain = require "demon.chain"

local test = require "testlib"
local check = test.check
local function measured(what, x) print(string.format("%-58s %.3g", what, x)) return x end
local function relative(a, b) return math.abs(a - b) / math.abs(b) end

-- log of the Binomial(n, 1/2) law at k (a table per n, built once).
local log_binomials = {}
local function log_binomial(n, k)
  local t = log_binomials[n]
  if not t then
    t = { [0] = -n * math.log(2) }
    for q = 1, n do t[q] = t[q - 1] + math.log(n - q + 1) - math.log(q) end
    log_binomials[n] = t
  end
  return t[k]
end

-- ** Ehrenfest, 1-D: rates up = mu (n - i), down = mu i ******************
do
  local n, mu = 60, 1.7
  local c = chain.new { n1 = n, rates = function(i) return mu * (n - i), mu * i end }
  local pi, residual = c:stationary()
  local worst = 0
  for i = 0, n do worst = math.max(worst, relative(pi[i + 1], math.exp(log_binomial(n, i)))) end
  check(measured("Ehrenfest n = 60, pi: worst relative error", worst) < 1e-12, "Ehrenfest n = 60: pi against Binomial(60, 1/2): worst relative error %.3g", worst)
  check(residual < 1e-12, "Ehrenfest n = 60: balance residual %.3g", residual)

  -- the same as lists: the list form and the function form are one chain
  local up, down = {}, {}
  for i = 0, n do up[i + 1], down[i + 1] = mu * (n - i), mu * i end
  local same = chain.new { n1 = n, up1 = up, down1 = down }:stationary()
  local identical = true
  for k = 1, n + 1 do identical = identical and same[k] == pi[k] end
  check(identical, "the list and function forms give the same pi, bit for bit")
end

-- n = 1000: pi(0) = 2^-1000 ~ 9e-302, beside the smallest double; log pi
-- keeps it exactly, pi reports what a double holds
do
  local n = 1000
  local c = chain.new { n1 = n, rates = function(i) return n - i, i end }
  local logpi = c:stationary { log = true }
  local pi = c:stationary()
  local worst = 0
  for i = 0, n do worst = math.max(worst, math.abs(logpi[i + 1] - log_binomial(n, i))) end
  -- absolute error of log pi = relative error of pi; the reference sums
  -- 2000 logarithms of size <= 7: its own error is ~ 2000 * 7 * 1.1e-16
  check(measured("Ehrenfest n = 1000, log pi: worst error", worst) < 1e-11, "Ehrenfest n = 1000: log pi against the binomial: worst error %.3g", worst)
  check(pi[1] > 0 and relative(pi[1], 2 ^ -1000) < 1e-12,
        "Ehrenfest n = 1000: pi(0) = 2^-1000 held in a double: got %.17g", pi[1])
end

-- ** Two independent Ehrenfest chains: the product of binomials ***********
local function ehrenfest2(n1, n2, mu1, mu2, jlo, jhi)
  return chain.new { n1 = n1, n2 = n2, jlo = jlo, jhi = jhi, rates = function(i, j)
    return mu1 * (n1 - i), mu1 * i, mu2 * (n2 - j), mu2 * j
  end }
end

-- pi against the product of binomials cut to the windows and normalised
local function product_error(c, n1, n2, jlo, jhi)
  local log_z, terms = -math.huge, {}
  local function inside(i, j) return not jlo or (j >= jlo[i + 1] and j <= jhi[i + 1]) end
  local top = -math.huge
  for i = 0, n1 do for j = 0, n2 do
    if inside(i, j) then
      local l = log_binomial(n1, i) + log_binomial(n2, j)
      terms[#terms + 1] = l
      top = math.max(top, l)
    end
  end end
  local sum = 0
  for _, l in ipairs(terms) do sum = sum + math.exp(l - top) end
  log_z = top + math.log(sum)
  local logpi = c:stationary { log = true }
  local worst = 0
  for i = 0, n1 do for j = 0, n2 do
    local k = c:index(i, j)
    if inside(i, j) then
      worst = math.max(worst, math.abs(logpi[k] - (log_binomial(n1, i) + log_binomial(n2, j) - log_z)))
    else
      check(logpi[k] == -math.huge, "log pi outside the windows is -inf at (%d, %d)", i, j)
    end
  end end
  return worst
end

do
  local n1, n2 = 30, 40
  local c = ehrenfest2(n1, n2, 1, 2.5)
  local worst = product_error(c, n1, n2)
  check(measured("Ehrenfest 30 x 40, log pi: worst error", worst) < 1e-12, "two Ehrenfest chains 30 x 40: pi against the product: worst %.3g", worst)
  local pi, residual = c:stationary()
  local total = 0
  for _, p in ipairs(pi) do total = total + p end
  check(math.abs(total - 1) < 1e-13, "pi sums to 1: %.17g", total)
  check(residual < 1e-12, "30 x 40: balance residual %.3g", residual)
end

-- on windows that move with i (a band around the diagonal, each layer
-- overlapping the next): a reversible chain cut to a connected set
do
  local n1, n2 = 50, 50
  local jlo, jhi = {}, {}
  for i = 0, n1 do jlo[i + 1], jhi[i + 1] = math.max(0, i - 8), math.min(n2, i + 5) end
  local worst = product_error(ehrenfest2(n1, n2, 1.3, 0.7, jlo, jhi), n1, n2, jlo, jhi)
  check(measured("Ehrenfest 50 x 50 on a band, log pi: worst error", worst) < 1e-12, "a band of windows on 50 x 50: pi against the cut product: worst %.3g", worst)
end

-- 500 x 500 on a band of 11: the corner (0, 0) has pi ~ 2^-1000 of the
-- whole lattice, the band's own law spans 1e-300..1e-2
do
  local n = 500
  local jlo, jhi = {}, {}
  for i = 0, n do jlo[i + 1], jhi[i + 1] = math.max(0, i - 5), math.min(n, i + 5) end
  local worst = product_error(ehrenfest2(n, n, 1, 1, jlo, jhi), n, n, jlo, jhi)
  check(measured("Ehrenfest 500 x 500 on a band of 11, log pi: worst", worst) < 1e-11, "a band of 11 on 500 x 500: log pi against the cut product: worst %.3g", worst)
end

-- ** A double well: the classical sums for the mean first-passage time ****
-- pi_i ~ exp(-U(i)), U a double well of height h between minima at n/4 and
-- 3n/4; up_i = exp(-(U(i+1) - U(i))/2), down_i+1 = exp((U(i+1) - U(i))/2):
-- detailed balance pi_i up_i = pi_i+1 down_i+1.
local n, h = 60, 9
local function U(i)
  local x = (2 * i - n) / (n / 2)       -- -2 .. 2, wells at -1 and 1
  return h * (x * x - 1) ^ 2
end
local up, down = {}, {}
for i = 0, n do
  up[i + 1] = i < n and math.exp(-(U(i + 1) - U(i)) / 2) or 0
  down[i + 1] = i > 0 and math.exp((U(i) - U(i - 1)) / 2) or 0
end
local weight = {}                        -- the product formula, unnormalised
weight[1] = 1
for i = 1, n do weight[i + 1] = weight[i] * up[i] / down[i + 1] end

-- tau(i -> k), i < k: sum_{m=i}^{k-1} 1/(pi_m up_m) sum_{l<=m} pi_l
local function tau_up(i, k)
  local t = 0
  for m = i, k - 1 do
    local below = 0
    for l = 0, m do below = below + weight[l + 1] end
    t = t + below / (weight[m + 1] * up[m + 1])
  end
  return t
end
-- tau(i -> k), i > k: sum_{m=k+1}^{i} 1/(pi_m down_m) sum_{l>=m} pi_l
local function tau_down(i, k)
  local t = 0
  for m = k + 1, i do
    local above = 0
    for l = m, n do above = above + weight[l + 1] end
    t = t + above / (weight[m + 1] * down[m + 1])
  end
  return t
end

do
  local well = chain.new { n1 = n, up1 = up, down1 = down }
  local k = 3 * n // 4
  local tau = well:mfpt(function(i) return i == k end)
  local worst = 0
  for i = 0, n do
    local exact = i < k and tau_up(i, k) or i > k and tau_down(i, k) or 0
    if i == k then check(tau[i + 1] == 0, "tau is 0 on the target")
    else worst = math.max(worst, relative(tau[i + 1], exact)) end
  end
  check(measured("double well, tau(i -> 3n/4): worst relative error", worst) < 1e-10, "double well: tau(i -> 3n/4) against the classical sums: worst %.3g", worst)
  check(tau[1] > 1e3, "the barrier makes the passage slow: tau(0 -> 3n/4) = %.4g", tau[1])

  -- residence between the wells A = {i >= 3n/4}, B = {i <= n/4}: a 1-D
  -- chain enters A at 3n/4 and B at n/4, so the times are two passages
  local lo, hi = n // 4, 3 * n // 4
  local r = well:residence(function(i) return i >= hi end, function(i) return i <= lo end)
  check(relative(r.a, tau_down(hi, lo)) < 1e-10, "residence in A: %.17g, expected %.17g", r.a, tau_down(hi, lo))
  check(relative(r.b, tau_up(lo, hi)) < 1e-10, "residence in B: %.17g, expected %.17g", r.b, tau_up(lo, hi))
  check(math.abs(r.entrance_a[hi + 1] - 1) < 1e-13 and math.abs(r.entrance_b[lo + 1] - 1) < 1e-13,
        "entrances at 3n/4 and n/4: %.17g, %.17g", r.entrance_a[hi + 1], r.entrance_b[lo + 1])

  -- the entrance law: all the mass enters; the mean time before entering
  -- is the mean first-passage time from the starting law (an identity)
  local from = {}
  for i = 0, n do from[i + 1] = i < 10 and 1 or 0 end
  local into, occupation = well:entrance(function(i) return i == k end, from)
  local mass, time, expected = 0, 0, 0
  for i = 0, n do
    mass, time = mass + into[i + 1], time + occupation[i + 1]
    expected = expected + from[i + 1] / 10 * tau[i + 1]
  end
  check(math.abs(mass - 1) < 1e-13 and into[k + 1] == mass, "all of the law enters at k: %.17g", mass)
  check(relative(time, expected) < 1e-12, "occupation before entering %.17g = mean passage time %.17g", time, expected)
end

-- the double well in i, an independent Ehrenfest chain in j: the time to
-- reach i = 3n/4 does not depend on j
do
  local n2 = 20
  local c = chain.new { n1 = n, n2 = n2, rates = function(i, j)
    return up[i + 1], down[i + 1], 3 * (n2 - j), 3 * j
  end }
  local k = 3 * n // 4
  local tau = c:mfpt(function(i) return i == k end)
  local worst = 0
  for i = 0, n do
    local exact = i < k and tau_up(i, k) or i > k and tau_down(i, k) or 0
    for j = 0, n2 do
      local t = tau[c:index(i, j)]
      if i == k then check(t == 0, "tau = 0 on the target line")
      else worst = math.max(worst, relative(t, exact)) end
    end
  end
  check(measured("2-D, j independent, tau: worst relative error", worst) < 1e-10, "2-D, j independent: tau(i, j -> i = 3n/4) against the 1-D sums: worst %.3g", worst)
  local lo, hi = n // 4, 3 * n // 4
  local r = c:residence(function(i) return i >= hi end, function(i) return i <= lo end)
  check(relative(r.a, tau_down(hi, lo)) < 1e-10 and relative(r.b, tau_up(lo, hi)) < 1e-10,
        "2-D residence times %.17g, %.17g against the 1-D %.17g, %.17g", r.a, r.b, tau_down(hi, lo), tau_up(lo, hi))
end

test.done()
