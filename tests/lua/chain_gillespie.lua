-- SPDX-License-Identifier: GPL-3.0-or-later
-- chain_gillespie.lua — Gillespie trajectories of demon.chain against the
-- exact solver, with tests whose false-alarm rate is known:
--   * the time-weighted occupancy of one long run against pi, by a chi^2
--     test with the run's exact asymptotic covariance (the Markov-chain
--     central limit theorem): p > 1e-3;
--   * the mean of sampled first-passage times against c:mfpt, within 4
--     standard errors (a false alarm once in 16000 runs);
--   * determinism: the same seed gives the same run, bit for bit.
-- The chain is not reversible (its rates circulate), so nothing here
-- leans on detailed balance.

local chain = require "demon.chain"

local test = require "testlib"
local check = test.check

-- A 3 x 3 lattice: 9 states, so the occupancy has 8 free components (an
-- even number, for the closed form of the chi^2 tail below).
local n1, n2 = 2, 2
local c = chain.new { n1 = n1, n2 = n2, rates = function(i, j)
  return i < n1 and 1 + 0.5 * j or 0, i > 0 and 0.7 + 0.3 * i or 0,
         j < n2 and 0.8 * (1 + i) or 0, j > 0 and 0.6 + 0.4 * (n1 - i) or 0
end }
local S = (n1 + 1) * (n2 + 1)
local pi = c:stationary()

-- The asymptotic covariance of the occupancy fractions f of a run of
-- duration T: T cov(f_a, f_b) -> pi_a Z_ab + pi_b Z_ba, Z the deviation
-- matrix int_0^inf (P_t - 1 pi) dt.  From the mean first-passage times
-- m_ab (m_bb = 0): Z_ab = Z_bb - pi_b m_ab, Z_bb = pi_b sum_a pi_a m_ab.
local Z = {}
for b = 1, S do
  local m = c:mfpt(function(i, j) return c:index(i, j) == b end)
  local zbb = 0
  for a = 1, S do zbb = zbb + pi[a] * m[a] end
  zbb = pi[b] * zbb
  for a = 1, S do
    Z[a] = Z[a] or {}
    Z[a][b] = zbb - pi[b] * m[a]
  end
end

-- x' M^-1 x by Gaussian elimination (M symmetric positive definite).
local function quadratic_form(M, x)
  local d = #x
  local A, v = {}, {}
  for r = 1, d do
    A[r], v[r] = {}, x[r]
    for q = 1, d do A[r][q] = M[r][q] end
  end
  for k = 1, d do
    for r = k + 1, d do
      local l = A[r][k] / A[k][k]
      for q = k, d do A[r][q] = A[r][q] - l * A[k][q] end
      v[r] = v[r] - l * v[k]
    end
  end
  local y = {}
  for r = d, 1, -1 do
    local s = v[r]
    for q = r + 1, d do s = s - A[r][q] * y[q] end
    y[r] = s / A[r][r]
  end
  local form = 0
  for r = 1, d do form = form + x[r] * y[r] end
  return form
end

-- P(chi^2_d > x) for even d.
local function chi2_tail(x, d)
  local term, sum = 1, 1
  for k = 1, d // 2 - 1 do
    term = term * (x / 2) / k
    sum = sum + term
  end
  return math.exp(-x / 2) * sum
end

do
  local T = 2e5
  local run = c:sample { start = { 0, 0 }, time = T, step = 0.5, seed = 11 }
  local total = 0
  for _, t in ipairs(run.occupancy) do total = total + t end
  check(math.abs(total - T) < 1e-9 * T, "the occupancy adds up to the run's time: %.17g", total)
  check(#run.i == math.floor(T / 0.5) + 1 and #run.j == #run.i, "floor(T/step) + 1 samples: %d", #run.i)
  check(run.i[1] == 0 and run.j[1] == 0, "the first sample is the start")
  local d = S - 1
  local x, M = {}, {}
  for a = 1, d do
    x[a] = run.occupancy[a] / T - pi[a]
    M[a] = {}
    for b = 1, d do M[a][b] = (pi[a] * Z[a][b] + pi[b] * Z[b][a]) / T end
  end
  local chi2 = quadratic_form(M, x)
  local p = chi2_tail(chi2, d)
  print(string.format("occupancy of a run of %g against pi: chi2 = %.3f on %d dof, p = %.3g, %d jumps",
                      T, chi2, d, p, run.jumps))
  check(p > 1e-3, "occupancy against pi: chi2 = %.3f on %d degrees of freedom, p = %.3g", chi2, d, p)

  -- the samples every 0.5 agree with the occupancy of the same run: a
  -- state's share of the samples is its share of the time, to within the
  -- same statistics (here only a loose check of the bookkeeping: 5%)
  local count = 0
  for k = 1, #run.i do if run.i[k] == 1 and run.j[k] == 1 then count = count + 1 end end
  local share, time_share = count / #run.i, run.occupancy[c:index(1, 1)] / T
  check(math.abs(share - time_share) < 0.05 * time_share, "samples at (1, 1): %.4f of them, %.4f of the time", share, time_share)

  -- determinism
  local again = c:sample { start = { 0, 0 }, time = T, step = 0.5, seed = 11 }
  local same = again.jumps == run.jumps
  for k = 1, S do same = same and again.occupancy[k] == run.occupancy[k] end
  for k = 1, #run.i, 997 do same = same and again.i[k] == run.i[k] and again.j[k] == run.j[k] end
  check(same, "the same seed gives the same run, bit for bit")
  local other = c:sample { start = { 0, 0 }, time = T, step = 0.5, seed = 12 }
  check(other.occupancy[1] ~= run.occupancy[1], "another seed, another run")
end

-- first-passage times from (0, 0) into the corner (2, 2)
do
  local target = function(i, j) return i == 2 and j == 2 end
  local tau = c:mfpt(target)
  local count = 4000
  local times = c:passage { start = { 0, 0 }, target = target, count = count, seed = 5 }
  check(#times == count, "count passage times")
  local mean, sq = 0, 0
  for _, t in ipairs(times) do mean = mean + t end
  mean = mean / count
  for _, t in ipairs(times) do sq = sq + (t - mean) ^ 2 end
  local se = math.sqrt(sq / (count - 1) / count)
  print(string.format("first passage (0,0) -> (2,2): sampled %.4f +- %.4f, exact %.4f (%.2f se)",
                      mean, se, tau[1], (mean - tau[1]) / se))
  check(math.abs(mean - tau[1]) < 4 * se, "passage times: mean %.5g +- %.2g, exact %.5g", mean, se, tau[1])
  local again = c:passage { start = { 0, 0 }, target = target, count = count, seed = 5 }
  check(again[count] == times[count], "passage times: the same seed, the same times")
  local zero = c:passage { start = { 2, 2 }, target = target, count = 3, seed = 5 }
  check(zero[1] == 0 and zero[3] == 0, "a walk that starts on the target takes no time")
end

-- residence times in a 2-D double well (a well of i + j, a valley along
-- i = j) against the flips of a long run as analysis.flips counts them,
-- with hysteresis A = {i + j >= 14}, B = {i + j <= 6}.  The residences of
-- a Markov chain are independent (each flip starts afresh from the
-- entrance law), so their standard error is sd/sqrt(count); sampling the
-- run every dt sees each flip up to dt late, a bias of at most dt.
do
  local analysis = require "demon.analysis"
  local n, height, valley = 10, 2, 2
  local function U(i, j)
    local x, y = (i + j - n) / (n / 2), (i - j) / n
    return height * (x * x - 1) ^ 2 + valley * y * y
  end
  local function rate(i, j, di, dj)
    local a, b = i + di, j + dj
    if a < 0 or a > n or b < 0 or b > n then return 0 end
    return math.exp(-(U(a, b) - U(i, j)) / 2)
  end
  local well = chain.new { n1 = n, n2 = n, rates = function(i, j)
    return rate(i, j, 1, 0), rate(i, j, -1, 0), rate(i, j, 0, 1), rate(i, j, 0, -1)
  end }
  local r = well:residence(function(i, j) return i + j >= 14 end, function(i, j) return i + j <= 6 end)
  local T, dt = 1e5, 0.25
  local run = well:sample { start = { 5, 5 }, time = T, step = dt, seed = 3 }
  local t, v = {}, {}
  for q = 1, #run.i do t[q], v[q] = (q - 1) * dt, run.i[q] + run.j[q] - n end
  local f = analysis.flips(t, v, { h = 3.5 })
  local count, mean, sq = #f.residences, 0, 0
  for _, d in ipairs(f.residences) do mean = mean + d end
  mean = mean / count
  for _, d in ipairs(f.residences) do sq = sq + (d - mean) ^ 2 end
  local se = math.sqrt(sq / (count - 1) / count)
  local exact = (r.a + r.b) / 2                   -- residences of both kinds alternate
  print(string.format("residence in a 2-D double well: %d flips, %.3f +- %.3f, exact %.3f (a %.3f, b %.3f, %d rounds)",
                      count, mean, se, exact, r.a, r.b, r.rounds))
  check(count > 500, "enough flips: %d", count)
  check(math.abs(mean - exact) < 4 * se + dt, "residence: sampled %.4g +- %.2g, exact %.4g", mean, se, exact)
end

test.done()
