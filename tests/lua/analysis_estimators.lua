-- SPDX-License-Identifier: GPL-3.0-or-later
-- analysis_estimators.lua — the order parameters, the most probable value
-- eps* and the flip detector of demon.analysis, on synthetic data whose
-- answers are known: unimodal (eps* exactly 0), bimodal +-a (eps* = a),
-- flat-topped (eps* = 0 for the exact shape; see docs/lua-api.md), and
-- square waves with noise (flips and residence times).

local A = require "demon.analysis"
local stats = require "demon.stats"

local test = require "testlib"
local check, near = test.check, test.near

-- Reproducible Gaussian numbers (Box-Muller on Lua's generator).
local function gauss()
  local u1, u2 = math.random(), math.random()
  return math.sqrt(-2 * math.log(1 - u1)) * math.cos(2 * math.pi * u2)
end

local N = 1000
local sigma0 = 1 / (2 * math.sqrt(N))

-- Weights on the lattice n = 0..N of a density of eps.
local function lattice_of(density)
  local w = {}
  for n = 0, N do w[n + 1] = density(A.asymmetry_of(N, n)) end
  return A.lattice(w, N)
end
local function normal(x, m, s) return math.exp(-0.5 * ((x - m) / s) ^ 2) end

-- ** Basics ******************************************************************
near(A.asymmetry_of(N, 0), 0.5, 0, "eps(0, N)")
near(A.asymmetry_of(N, N), -0.5, 0, "eps(N, N)")
near(A.asymmetry_of(N, N // 2), 0, 0, "eps(N/2, N)")
near(A.asymmetry_of(0, 0), 0, 0, "eps(0, 0): no particles, no asymmetry")
for n = 0, 7 do near(A.asymmetry_of(7, n), -A.asymmetry_of(7, 7 - n), 0, "eps(n, N) = -eps(N - n, N)") end
check(not pcall(A.asymmetry_of, 3, 4), "eps(4, 3): more on the left than in all is refused")
-- between two whole numbers eps is linear in n: (N - 2n)/(2N) to round-off
for _, z in ipairs { 0.25, 2.5, 6.999 } do
  near(A.asymmetry_of(7, z), (7 - 2 * z) / 14, 4e-16, "eps(" .. z .. ", 7) between the lattice points")
end
do  -- the same rule as the engine's sim:asymmetry(), exactly
  local sim = demon.new { species = { { name = "a", mass = 1, diameter = 1, count = 37 },
                                      { name = "b", mass = 2, diameter = 1, count = 12 } },
                          packing = 0.02, separators = { { x = 0.5, from = 0.4, to = 1 } }, seed = 3 }
  local counts, eps, by = sim:counts(), sim:asymmetry()
  check(A.asymmetry_of(49, counts[1].total) == eps, "eps of the counts = sim:asymmetry(), got %.17g and %.17g",
        A.asymmetry_of(49, counts[1].total), eps)
  check(A.asymmetry_of(12, counts[1].b) == by.b, "eps of species b's counts = sim:asymmetry()")
  sim:close()
end
do
  local sw, mean, mean_abs, sd = A.moments{ x = { -0.2, 0.1, 0.3 }, w = { 1, 2, 1 } }
  near(sw, 4, 0, "moments: weight")
  near(mean, 0.075, 1e-15, "moments: mean")
  near(mean_abs, 0.175, 1e-15, "moments: mean |x|")
  near(sd, math.sqrt((0.04 + 0.02 + 0.09) / 4 - 0.075 ^ 2), 1e-15, "moments: sd")
end

-- ** Unimodal: eps* is exactly 0 *********************************************
-- The exact distribution of N grains placed at random (binomial).
do
  local w, lp = {}, {}
  for n = 0, N do
    lp[n + 1] = (n > 0 and lp[n] or 0) + (n > 0 and math.log(N - n + 1) - math.log(n) or 0)
  end
  for n = 0, N do w[n + 1] = math.exp(lp[n + 1] - lp[N // 2 + 1]) end
  local d = A.lattice(w, N)
  for _, scale in ipairs { 0.25, 0.5, 1, 2 } do
    local star = A.most_probable(d, { scale = scale })
    check(star == 0, "binomial, scale %g: eps* = %g, expected exactly 0", scale, star)
  end
  local op = A.order_parameters(d)
  near(op.sd, sigma0, 1e-4, "binomial: sd = 1/(2 sqrt N)")
  near(op.mean_abs, 1 / math.sqrt(2 * math.pi * N), 2e-4, "binomial: <|eps|> = 1/sqrt(2 pi N)")
  check(op.abs_mean < 1e-12 and op.star == 0, "binomial: |<eps>| = %g, eps* = %g", op.abs_mean, op.star)
end

-- A sampled Gaussian, correlated in time like a real series (AR(1), about
-- 2000 independent samples), on the lattice: 0 for every seed.
for seed = 1, 6 do
  math.randomseed(seed)
  local counts, x, rho = {}, 0, 0.99
  for _ = 1, 200000 do
    x = rho * x + math.sqrt(1 - rho * rho) * 2 * sigma0 * gauss()
    local n = math.floor(N * (0.5 - x) + 0.5)
    counts[n + 1] = (counts[n + 1] or 0) + 1
  end
  local star = A.most_probable(A.lattice(counts, N))
  check(star == 0, "sampled Gaussian, seed %d: eps* = %g, expected exactly 0", seed, star)
end

-- Independent continuous samples with Silverman's bandwidth: 0 too.
for seed = 1, 4 do
  math.randomseed(100 + seed)
  local x = {}
  for i = 1, 5000 do x[i] = 0.03 * gauss() end
  local star, info = A.most_probable(A.samples(x))
  check(star == 0, "continuous Gaussian, seed %d: eps* = %g (h = %g), expected 0", seed, star,
        info.bandwidth)
end

-- ** Bimodal: eps* = a ********************************************************
do
  local a, s = 0.15, 0.02
  local d = lattice_of(function(e) return normal(e, a, s) + normal(e, -a, s) end)
  local star, info = A.most_probable(d)
  near(star, a, 2e-4, "exact bimodal +-0.15: eps*")
  check(info.dip > 0.99, "exact bimodal: dip %g, expected ~1", info.dip)
  -- an asymmetric pair of peaks (more time on one side) gives the same eps*
  d = lattice_of(function(e) return 3 * normal(e, a, s) + normal(e, -a, s) end)
  near(A.most_probable(d), a, 2e-4, "unequal bimodal: eps*")
  -- two peaks too close to separate (a < s: the mixture has one maximum)
  d = lattice_of(function(e) return normal(e, 0.9 * s, s) + normal(e, -0.9 * s, s) end)
  check(A.most_probable(d) == 0, "peaks at +-0.9 s: eps* = %g, expected 0", A.most_probable(d))
  -- well separated peaks at a = 2 s are found, slightly pulled in by the
  -- smoothing (the kernel widens each peak from s to sqrt(s^2 + h^2))
  d = lattice_of(function(e) return normal(e, 2 * s, s) + normal(e, -2 * s, s) end)
  local st = A.most_probable(d)
  check(st > 1.6 * s and st <= 2 * s, "peaks at +-2 s: eps* = %g, expected in (1.6 s, 2 s]", st)
end

-- Sampled bimodal series (a two-state process with flips), and stability
-- against binning: the same samples put in bins 2/N and 4/N wide give
-- eps* within a fraction of the bandwidth.
do
  math.randomseed(7)
  local a, s = 0.12, 0.025
  local counts, raw = {}, {}
  local side, x = 1, 0
  for i = 1, 100000 do
    if math.random() < 1e-3 then side = -side end
    x = side * a + s * gauss()
    raw[i] = x
    local n = math.max(0, math.min(N, math.floor(N * (0.5 - x) + 0.5)))
    counts[n + 1] = (counts[n + 1] or 0) + 1
  end
  local d = A.lattice(counts, N)
  local star, info = A.most_probable(d)
  near(star, a, 0.004, "sampled bimodal: eps*")
  for _, width in ipairs { 2, 4 } do
    local h = stats.histogram { lo = -0.5 - 0.5 / N, hi = 0.5 + (width - 0.5) / N,
                                bins = math.ceil((N + 1) / width) }
    for _, v in ipairs(raw) do h:add(v) end
    local xb, wb = {}, {}
    for b = 1, h:bins() do
      local lo, hi = h:range(b)
      if h:get(b) > 0 then xb[#xb + 1], wb[#wb + 1] = (lo + hi) / 2, h:get(b) end
    end
    local sb = A.most_probable({ x = xb, w = wb }, { N = N })
    near(sb, star, 0.25 * info.bandwidth, "sampled bimodal binned by " .. width .. "/N: eps*")
  end
  local op = A.order_parameters(d)
  check(op.mean_abs > 0.11 and op.mean_abs < 0.13, "sampled bimodal: <|eps|> = %g", op.mean_abs)
  check(op.abs_mean < op.mean_abs, "sampled bimodal: |<eps>| = %g < <|eps|>", op.abs_mean)
end

-- ** Flat-topped **************************************************************
-- The exact flat top (uniform on |eps| <= w): the smoothed shape is a
-- uniform convolved with a Gaussian, log-concave, so its maximum is at 0
-- and eps* = 0 exactly.  A sampled flat top has a noisy plateau whose
-- highest bump can sit anywhere on it: eps* is then somewhere in [0, w],
-- and the dip is small (a plateau, not two peaks).
do
  local wdt = 0.1
  local d = lattice_of(function(e) return math.abs(e) <= wdt and 1 or 0 end)
  local star = A.most_probable(d)
  check(star == 0, "exact flat top: eps* = %g, expected exactly 0", star)
  math.randomseed(11)
  local counts = {}
  for _ = 1, 50000 do
    local n = math.floor(N * (0.5 - (2 * math.random() - 1) * wdt) + 0.5)
    counts[n + 1] = (counts[n + 1] or 0) + 1
  end
  local s2, info = A.most_probable(A.lattice(counts, N))
  check(s2 >= 0 and s2 <= wdt, "sampled flat top: eps* = %g, expected in [0, %g]", s2, wdt)
  check(info.dip < 0.05, "sampled flat top: dip %g, expected small", info.dip)
end

-- ** Pooling **********************************************************************
do
  local d1 = { x = { 0.1 }, w = { 2 }, N = 10 }
  local d2 = { x = { -0.1, 0 }, w = { 1, 1 }, N = 10 }
  local p = A.pool({ d1, d2 }, { 1, 2 })
  local sw, mean = A.moments(p)
  near(sw, 6, 0, "pool: weight")
  near(mean, 0, 1e-15, "pool: mean")
end

-- The pdf of a pooled lattice distribution: each value once, integral 1.
do
  local w = {}
  for n = 0, 10 do w[n + 1] = n end
  local d = A.lattice(w, 10)
  local p2 = A.pool({ d, d })
  p2.N = 10
  local x, p = A.pdf(p2)
  check(#x == 10, "pdf of a pool: %d distinct values, expected 10", #x)
  local sum = 0
  for i = 1, #p do sum = sum + p[i] / 10 end
  near(sum, 1, 1e-12, "pdf of a pool: integral")
  for i = 2, #x do check(x[i] > x[i - 1], "pdf: values sorted and distinct") end
end

-- Column files: written atomically, read back with their parameters.
do
  local columns = require "demon.columns"
  local path = os.tmpname()
  columns.write(path, { title = "a test\nsecond line", params = { { "N", 10 }, { "alpha", 0.9 }, { "name", "x y" } },
                        names = { "a", "b" }, rows = { { 1, 0.5 }, { 2, -1e-20 } } })
  local t = columns.read(path)
  check(t.params.N == 10 and t.params.alpha == 0.9 and t.params.name == "x y" and t.params.demon == demon.version,
        "columns: parameters read back")
  check(#t.rows == 2 and t.columns.b[2] == -1e-20 and t.names[2] == "b" and t.title == "a test", "columns: data read back")
  check(io.open(path .. ".part") == nil, "columns: no .part left")
  os.remove(path)
end

-- ** Flips with hysteresis ****************************************************
-- A square wave of period 2T (residences T) with noise that crosses 0
-- often but never the thresholds: exactly the flips of the wave.
do
  math.randomseed(3)
  local T, n = 50, 1000
  local t, x = {}, {}
  for i = 1, n do
    t[i] = i - 1
    local side = ((i - 1) // T) % 2 == 0 and 1 or -1
    x[i] = side * 0.1 + 0.04 * (2 * math.random() - 1)
    if i % T == T // 2 then x[i] = -side * 0.03 end       -- a zero crossing, not a flip
  end
  local r = A.flips(t, x, { h = 0.05 })
  check(#r.flips == n // T - 1, "square wave: %d flips, expected %d", #r.flips, n // T - 1)
  check(#r.residences == n // T - 2, "square wave: %d residences", #r.residences)
  for _, v in ipairs(r.residences) do near(v, T, 0, "square wave: residence") end
  near(r.first, T, 0, "square wave: first (censored) residence")
  near(r.mean, (n - 1) / (n // T - 1), 1e-12, "square wave: mean residence (time / flips)")
  -- with the thresholds at 0 every sign change of the noise counts
  local r0 = A.flips(t, x, { h = 0 })
  check(#r0.flips > #r.flips, "h = 0 counts the zero crossings too (%d)", #r0.flips)
end

-- Exponential residences of a random telegraph process: the mean residence
-- and the survival function's slope give the rate.
do
  math.randomseed(5)
  local rate, t, x, side = 0.01, {}, {}, 1
  for i = 1, 400000 do
    if math.random() < rate then side = -side end
    t[i], x[i] = i, side * 0.2 + 0.02 * gauss()
  end
  local r = A.flips(t, x, { h = 0.1 })
  near(r.mean, 1 / rate, 0.08 / rate, "telegraph: mean residence")
  local tau, S = A.survival(r.residences)
  check(#tau == #r.residences and S[1] == 1, "survival: starts at 1")
  -- S(2/rate) ~ exp(-2)
  local k = 1
  while tau[k] < 2 / rate do k = k + 1 end
  near(S[k], math.exp(-2), 0.03, "telegraph: S(2/rate)")
end

test.done()
