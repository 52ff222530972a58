-- SPDX-License-Identifier: GPL-3.0-or-later
-- flux.lua — the two-species flux map of the Maxwell demon, and what it
-- predicts.
--
--   local flux = require "demon.flux"
--   local map = flux.map { record, ... }          -- pooled F_k(a, b) with errors
--   local F1, F2 = flux.fit(map, 1), flux.fit(map, 2)
--   local bal = flux.balance(F1, F2, N1, N2)      -- the flux balance at N1, N2
--   bal:fixed_points()                            --> { { a, b, eps1, eps2, stable }, ... }
--   local r = flux.rates(F1, F2, N1, N2)          -- the birth-death chain's rates
--
-- The picture (Eggers 1999; Mikkelsen et al. for two species): a
-- compartment holding a heavy and b light grains loses grains of species k
-- through the opening at a rate F_k(a, b) that depends on its own state
-- only.  With the left compartment at (a, b) and the right at
-- (N1 - a, N2 - b), the mean populations drift as
--     da/dt = F_1(N1 - a, N2 - b) - F_1(a, b),
--     db/dt = F_2(N1 - a, N2 - b) - F_2(a, b),
-- and the populations themselves perform a birth-death chain on the
-- lattice (a, b) with these four rates.  The symmetric state is always a
-- fixed point; it is stable while both eigenvalues of the Jacobian have
-- negative real parts, and past N* the stable fixed points are the two
-- asymmetric states.
--
-- A record is the engine's exact joint tallies of one run (sim:flux_joint,
-- as scenarios/paper/point.lua writes them to its .joint file), indexed by
-- the LEFT compartment's state (n1, n2):
--   { N1 =, N2 =, n1 = {}, n2 = {}, time = {},
--     out_left_1 = {}, out_left_2 = {}, out_right_1 = {}, out_right_2 = {} }
-- out_right_k counts grains of species k that left the right compartment
-- (then at N1 - n1, N2 - n2) while the left was at (n1, n2).
--
-- Pure functions of plain Lua tables; the least squares run in C
-- (demon.stats.linfit, GSL).  Tested on synthetic records made by a
-- chain with known rates (tests/lua/flux_map.lua).

local stats = require "demon.stats"

local M = {}

local function key(a, b) return a * 1048576 + b end

-- ** The map ***************************************************************

-- A record from a table read by demon.columns from a .joint file (its
-- header holds N_heavy and N_light).
function M.record(t)
  local p, c = t.params, t.columns
  local N1 = assert(p.N_heavy or p.N1, "demon.flux.record: the header has no N_heavy")
  local N2 = assert(p.N_light or p.N2, "demon.flux.record: the header has no N_light")
  for _, k in ipairs { "n1", "n2", "time", "out_left_1", "out_left_2", "out_right_1", "out_right_2" } do
    if not c[k] then error("demon.flux.record: no column " .. k .. " (expected a .joint file of point.lua)", 2) end
  end
  return { N1 = N1, N2 = N2, n1 = c.n1, n2 = c.n2, time = c.time,
           out_left_1 = c.out_left_1, out_left_2 = c.out_left_2,
           out_right_1 = c.out_right_1, out_right_2 = c.out_right_2 }
end

-- Pool records over both compartments (a compartment at (a, b), left or
-- right) and over the runs.  Returns the map as parallel columns over the
-- compartment states (a, b) met, sorted by a then b:
--   { a = {}, b = {}, time = {}, out1 = {}, out2 = {},
--     F1 = {}, F2 = {}, err1 = {}, err2 = {}, index = { [key] = i } }
-- F_k = out_k / time; err_k = sqrt(out_k) / time (Poisson: departures as
-- independent events; flux.fit's chi-square says how far that holds).
function M.map(records)
  local acc, order = {}, {}
  local function add(a, b, time, o1, o2)
    local k = key(a, b)
    local e = acc[k]
    if not e then
      e = { a = a, b = b, time = 0, out1 = 0, out2 = 0 }
      acc[k] = e
      order[#order + 1] = e
    end
    e.time, e.out1, e.out2 = e.time + time, e.out1 + o1, e.out2 + o2
  end
  for _, r in ipairs(records) do
    for i = 1, #r.n1 do
      local a, b, t = r.n1[i], r.n2[i], r.time[i]
      add(a, b, t, r.out_left_1[i], r.out_left_2[i])
      add(r.N1 - a, r.N2 - b, t, r.out_right_1[i], r.out_right_2[i])
    end
  end
  table.sort(order, function(x, y) if x.a ~= y.a then return x.a < y.a end return x.b < y.b end)
  local m = { a = {}, b = {}, time = {}, out1 = {}, out2 = {}, F1 = {}, F2 = {},
              err1 = {}, err2 = {}, index = {} }
  for i, e in ipairs(order) do
    m.a[i], m.b[i], m.time[i], m.out1[i], m.out2[i] = e.a, e.b, e.time, e.out1, e.out2
    local t = e.time
    m.F1[i] = t > 0 and e.out1 / t or 0 / 0
    m.F2[i] = t > 0 and e.out2 / t or 0 / 0
    m.err1[i] = t > 0 and math.sqrt(e.out1) / t or 0 / 0
    m.err2[i] = t > 0 and math.sqrt(e.out2) / t or 0 / 0
    m.index[key(e.a, e.b)] = i
  end
  return m
end

-- The balance of one record's tallies, an identity of any run: every
-- departure from a compartment is an arrival in the other, so along the
-- run every entry into a state of the left compartment is followed by an
-- exit from it, but at the run's first state (an exit without an entry)
-- and its last (an entry without an exit).  Arrivals at (a, b) are the
-- heavy departures from the left at (a + 1, b) and from the right at
-- (a - 1, b), and the light ones likewise; exits are the four departures
-- at (a, b).  Returns the sum over the states of |arrivals - exits| (2,
-- or 0 when the run ends where it began) and the number of states where
-- they differ.  Whatever the dynamics, Markov or not: so the time a run
-- spends in each state is the stationary law of the chain with the run's
-- own rates (departures / time), and that chain's pdf tests nothing.
function M.tally_balance(r)
  local index = {}
  for i = 1, #r.n1 do index[key(r.n1[i], r.n2[i])] = i end
  local function at(list, a, b)
    local i = index[key(a, b)]
    return i and list[i] or 0
  end
  local sum, states = 0, 0
  for i = 1, #r.n1 do
    local a, b = r.n1[i], r.n2[i]
    local exits = r.out_left_1[i] + r.out_left_2[i] + r.out_right_1[i] + r.out_right_2[i]
    local arrivals = at(r.out_left_1, a + 1, b) + at(r.out_left_2, a, b + 1) +
                     at(r.out_right_1, a - 1, b) + at(r.out_right_2, a, b - 1)
    local d = math.abs(arrivals - exits)
    if d > 0 then sum, states = sum + d, states + 1 end
  end
  return sum, states
end

-- Is (a, b) a state the map has data for (time > 0)?
function M.visited(map, a, b)
  local i = map.index[key(a, b)]
  return i ~= nil and map.time[i] > 0
end

-- ** The fit ***************************************************************

-- The monomials x^p y^q with p + q <= degree, in a fixed order.
local function monomials(degree)
  local list = {}
  for d = 0, degree do
    for p = d, 0, -1 do list[#list + 1] = { p, d - p } end
  end
  return list
end

-- A smooth map for species k (1 heavy, 2 light):
--   F_k(a, b) = n_k exp(P(a/s, b/s)),   n_1 = a, n_2 = b,
-- P a polynomial of total degree `degree` (default 3), s = opts.scale
-- (default: half the largest a + b of the map).  The factor n_k makes
-- F_k(0, .) = 0 exact; P is the log of the rate per grain, smooth in the
-- state.  Fitted by maximum likelihood with the departures of each state
-- Poisson of mean F_k time (a Poisson regression with log link and offset
-- log(n_k time), solved by iteratively reweighted least squares on GSL's
-- multifit): every state with time > 0 counts, those with few or no
-- departures too, without the bias a fit of log(out) would have.
-- opts.min_count (default 0): states with fewer departures are left out.
-- Beyond the region of the states fitted (a in f.box[1..2]; at each a,
-- the band of b the fitted states span) P is held at its value on the
-- region's edge.
-- Returns { k, degree, scale, c, cov, rate(a, b), grad(a, b) -> dF/da,
-- dF/db, chisq = the Pearson chi-square of the departures sum (O - E)^2 / E
-- over the states fitted that expect E >= 5, dof = their number less the
-- terms, states = how many were fitted, terms = #c, iterations }.
-- cov is the inverse Fisher information (the covariance of c if the
-- departures are Poisson; chisq / dof > 1 says by how much they are not).
function M.fit(map, k, opts)
  opts = opts or {}
  assert(k == 1 or k == 2, "demon.flux.fit: species 1 or 2")
  local degree = opts.degree or 3
  local min_count = opts.min_count or 0
  local scale = opts.scale
  if not scale then
    scale = 0
    for i = 1, #map.a do scale = math.max(scale, map.a[i] + map.b[i]) end
    scale = math.max(scale / 2, 1)
  end
  local terms = monomials(degree)
  local out = k == 1 and map.out1 or map.out2
  local X, O, offset, used = {}, {}, {}, {}
  local total = 0
  for i = 1, #map.a do
    local n = k == 1 and map.a[i] or map.b[i]
    if n > 0 and map.time[i] > 0 and out[i] >= min_count then
      local u, v = map.a[i] / scale, map.b[i] / scale
      local row = {}
      for j, t in ipairs(terms) do row[j] = u ^ t[1] * v ^ t[2] end
      X[#X + 1] = row
      O[#O + 1] = out[i]
      offset[#offset + 1] = math.log(n * map.time[i])
      used[#used + 1] = i
      total = total + out[i]
    end
  end
  if #X <= #terms or total == 0 then
    error(string.format("demon.flux.fit: %d states with departures of species %d (%d in all), need more than %d terms",
                        #X, k, total, #terms), 2)
  end
  -- IRLS from the constant rate that fits the total
  local eta, mu = {}, {}
  local sum_off = 0
  for q = 1, #X do sum_off = sum_off + math.exp(offset[q]) end
  local c0 = math.log(total / sum_off)
  for q = 1, #X do eta[q] = c0 + offset[q] end
  local lf, iterations, last = nil, 0, math.huge
  for it = 1, 50 do
    local z, w = {}, {}
    for q = 1, #X do
      mu[q] = math.exp(eta[q])
      w[q] = mu[q]
      z[q] = eta[q] - offset[q] + (O[q] - mu[q]) / mu[q]
    end
    lf = stats.linfit(X, z, w)
    local dev = 0
    for q = 1, #X do
      local e = offset[q]
      for j = 1, #terms do e = e + X[q][j] * lf.c[j] end
      eta[q] = e
      local m = math.exp(e)
      dev = dev + 2 * ((O[q] > 0 and O[q] * math.log(O[q] / m) or 0) - (O[q] - m))
    end
    iterations = it
    if math.abs(last - dev) <= 1e-10 * (1 + dev) then break end
    last = dev
  end
  local c = lf.c
  -- the region of the states fitted: a from alo to ahi, and at each
  -- integer a the band of b from bmin[a] to bmax[a] (a column with no state
  -- fitted takes its nearest neighbour's)
  local alo, ahi, blo, bhi = math.huge, -math.huge, math.huge, -math.huge
  local bmin, bmax = {}, {}
  for _, i in ipairs(used) do
    local a, b = map.a[i], map.b[i]
    alo, ahi = math.min(alo, a), math.max(ahi, a)
    blo, bhi = math.min(blo, b), math.max(bhi, b)
    bmin[a], bmax[a] = math.min(bmin[a] or b, b), math.max(bmax[a] or b, b)
  end
  for a = alo, ahi do
    if not bmin[a] then
      local d = 1
      while not bmin[a - d] and not bmin[a + d] do d = d + 1 end
      local n = bmin[a - d] and a - d or a + d
      bmin[a], bmax[a] = bmin[n], bmax[n]
    end
  end
  local f = { k = k, degree = degree, scale = scale, c = c, cov = lf.cov, terms = #terms,
              states = #X, iterations = iterations, box = { alo, ahi, blo, bhi } }
  -- P and its derivatives in a and b.  Beyond the region of the states
  -- fitted, P is held at its value on the region's edge (a polynomial
  -- extrapolated far runs off to any value; a rate per grain that stays
  -- what it was at the last state measured is the mildest guess, and the
  -- chain spends next to no time there).
  local up, vp = {}, {}                    -- powers of u and v, reused
  local function poly(a, b)
    local ca = math.max(alo, math.min(ahi, a))
    local col = math.floor(ca + 0.5)
    local cb = math.max(bmin[col], math.min(bmax[col], b))
    local u, v = ca / scale, cb / scale
    up[0], vp[0] = 1, 1
    for d = 1, degree do up[d], vp[d] = up[d - 1] * u, vp[d - 1] * v end
    local P, Pu, Pv = 0, 0, 0
    for j = 1, #terms do
      local t = terms[j]
      local p, q = t[1], t[2]
      P = P + c[j] * up[p] * vp[q]
      if p > 0 then Pu = Pu + c[j] * p * up[p - 1] * vp[q] end
      if q > 0 then Pv = Pv + c[j] * q * up[p] * vp[q - 1] end
    end
    if ca ~= a then Pu = 0 end
    if cb ~= b then Pv = 0 end
    return P, Pu / scale, Pv / scale
  end
  function f.rate(a, b)
    local n = k == 1 and a or b
    if n <= 0 then return 0 end
    return n * math.exp((poly(a, b)))
  end
  function f.grad(a, b)
    local n = k == 1 and a or b
    local P, Pa, Pb = poly(a, b)
    local g = math.exp(P)
    local Fa, Fb = n * g * Pa, n * g * Pb
    if k == 1 then Fa = Fa + g else Fb = Fb + g end
    return Fa, Fb
  end
  local chisq, cells = M.pearson(map, f, k, used)
  f.chisq, f.dof = chisq, math.max(cells - #terms, 1)
  return f
end

-- Pearson's chi-square of a map's departures of species k against a fit
-- F (anything with rate(a, b)), over its states expecting at least 5
-- departures (below, (O - E)^2 / E is too skewed to add up to a
-- chi-square); rows, when given, limits it to those rows of the map.
-- Returns the chi-square and the number of states in it.
function M.pearson(map, F, k, rows)
  local out = k == 1 and map.out1 or map.out2
  local chisq, cells = 0, 0
  for q = 1, rows and #rows or #map.a do
    local i = rows and rows[q] or q
    local E = F.rate(map.a[i], map.b[i]) * map.time[i]
    if E >= 5 then chisq, cells = chisq + (out[i] - E) ^ 2 / E, cells + 1 end
  end
  return chisq, cells
end

-- ** The flux balance ******************************************************

-- Eigenvalues of [[p, q], [r, s]]: real parts and whether they are complex.
local function eigen2(p, q, r, s)
  local tr, det = p + s, p * s - q * r
  local disc = tr * tr - 4 * det
  if disc >= 0 then
    local sq = math.sqrt(disc)
    return (tr - sq) / 2, (tr + sq) / 2, false
  end
  return tr / 2, tr / 2, true
end
M.eigen2 = eigen2

-- The flux balance of two compartments holding N1 heavy and N2 light
-- grains in all, with the maps F1, F2 (flux.fit results, or any tables
-- with rate and grad).  opts.inside(a, b), when given, says where the maps
-- may be trusted (both compartments' states are checked).
function M.balance(F1, F2, N1, N2, opts)
  opts = opts or {}
  local B = { N1 = N1, N2 = N2 }
  function B.drift(a, b)
    return F1.rate(N1 - a, N2 - b) - F1.rate(a, b), F2.rate(N1 - a, N2 - b) - F2.rate(a, b)
  end
  -- d(drift)/d(a, b): the right compartment's state moves the other way.
  function B.jacobian(a, b)
    local l1a, l1b = F1.grad(a, b)
    local r1a, r1b = F1.grad(N1 - a, N2 - b)
    local l2a, l2b = F2.grad(a, b)
    local r2a, r2b = F2.grad(N1 - a, N2 - b)
    return -r1a - l1a, -r1b - l1b, -r2a - l2a, -r2b - l2b
  end
  -- Linear stability at (a, b): the larger real part of the Jacobian's
  -- eigenvalues (< 0: stable).
  function B.growth(a, b)
    local _, hi = eigen2(B.jacobian(a, b))
    return hi
  end
  local function trusted(a, b)
    if a < 0 or b < 0 or a > N1 or b > N2 then return false end
    return not opts.inside or (opts.inside(a, b) and opts.inside(N1 - a, N2 - b))
  end
  -- Newton's method from (a, b); nil if it leaves the lattice or stalls.
  local function newton(a, b)
    for _ = 1, 60 do
      local f1, f2 = B.drift(a, b)
      local p, q, r, s = B.jacobian(a, b)
      local det = p * s - q * r
      if det == 0 or det ~= det then return nil end
      local da, db = (s * f1 - q * f2) / det, (p * f2 - r * f1) / det
      a, b = a - da, b - db
      if not (a > 0 and b >= 0 and a < N1 and b <= N2) then return nil end
      if math.abs(da) + math.abs(db) < 1e-10 * (N1 + N2) then return a, b end
    end
    return nil
  end
  -- The fixed points with eps1 > 0 (the heavy-rich compartment on the
  -- left; their mirror images are fixed points too), found by Newton's
  -- method from a grid of starts, each with its stability:
  -- { { a =, b =, eps1 =, eps2 =, eps =, stable =, growth = }, ... }
  -- sorted by eps1; the symmetric point is not in the list (see B.symmetric).
  function B.fixed_points()
    local found = {}
    for e1 = 0.02, 0.49, 0.06 do
      for e2 = -0.1, 0.49, 0.06 do
        local a, b = newton(N1 * (0.5 - e1), N2 * (0.5 - e2))
        if a and trusted(a, b) then
          local eps1 = (N1 - 2 * a) / (2 * N1)
          if eps1 > 1e-6 then
            local new = true
            for _, f in ipairs(found) do
              if math.abs(f.a - a) + math.abs(f.b - b) < 1e-6 * (N1 + N2) then new = false end
            end
            if new then
              local g = B.growth(a, b)
              found[#found + 1] = { a = a, b = b, eps1 = eps1, eps2 = (N2 - 2 * b) / (2 * N2),
                                    eps = (N1 + N2 - 2 * (a + b)) / (2 * (N1 + N2)),
                                    growth = g, stable = g < 0 }
            end
          end
        end
      end
    end
    table.sort(found, function(x, y) return x.eps1 < y.eps1 end)
    return found
  end
  -- The stable fixed point of largest eps1, or nil.
  function B.stable_branch()
    local best
    for _, f in ipairs(B.fixed_points()) do
      if f.stable and (not best or f.eps1 > best.eps1) then best = f end
    end
    return best
  end
  -- The symmetric point and its stability.
  function B.symmetric()
    local g = B.growth(N1 / 2, N2 / 2)
    return { a = N1 / 2, b = N2 / 2, growth = g, stable = g < 0 }
  end
  return B
end

-- ** The birth-death chain ************************************************

-- The four rates of the chain on the left compartment's state (i, j),
-- i = 0..N1, j = 0..N2, as flat lists indexed i * (N2 + 1) + j + 1 (the
-- form demon.chain takes): up1 = F1 of the right compartment (a heavy
-- grain comes in), down1 = F1 of the left (one leaves), and likewise for
-- species 2.  With windows jlo, jhi (lists of N1 + 1 bounds, as
-- demon.chain takes them) the rates are computed only in them (0
-- elsewhere, where the chain does not go) and the windows are set in the
-- result.
function M.rates(F1, F2, N1, N2, jlo, jhi)
  local r = { n1 = N1, n2 = N2, up1 = {}, down1 = {}, up2 = {}, down2 = {}, jlo = jlo, jhi = jhi }
  local size = (N1 + 1) * (N2 + 1)
  for s = 1, size do r.up1[s], r.down1[s], r.up2[s], r.down2[s] = 0, 0, 0, 0 end
  for i = 0, N1 do
    local lo, hi = jlo and jlo[i + 1] or 0, jhi and jhi[i + 1] or N2
    for j = lo, hi do
      local s = i * (N2 + 1) + j + 1
      if i < N1 then r.up1[s] = F1.rate(N1 - i, N2 - j) end
      if i > 0 then r.down1[s] = F1.rate(i, j) end
      if j < N2 then r.up2[s] = F2.rate(N1 - i, N2 - j) end
      if j > 0 then r.down2[s] = F2.rate(i, j) end
    end
  end
  return r
end

return M
