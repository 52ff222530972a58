-- SPDX-License-Identifier: GPL-3.0-or-later
-- gravity_flux.lua — Eggers' flux picture of compartments under gravity:
-- the flux function measured (tallies kept across the resets of the
-- engine's), fitted, and the flux model it gives.
--
--   local flux = require "demon.gravity_flux"
--   local t = flux.tally(sim)              -- sums sim:flux over resets
--   local guard = flux.guard(sim, { temperature = v0^2, tally = t })
--   sim:run{ time = 1e4, every = 5, call = function() guard:check() end }
--   t:collect()
--   local time, out = t:pooled()           -- all compartments together
--   local fit = flux.fit(time, out, { N = N })      --> fit.a, fit.B, fit.p ...
--   local roots = flux.fixed_points(fit.F, N)       --> { { n =, eps =, stable = }, ... }
--   local loop = flux.hysteresis{ k = 5, B = { ... }, p = 2 }
--
-- Eggers (PRL 83, 5322 (1999)): the rate at which particles leave a
-- compartment holding n of them is F(n) = A n^2 exp(-a n^2): n^2 because
-- the density at the window grows with n and the temperature falls as
-- 1/n^2 (the floor's injection against collisional loss), exp(-a n^2) the
-- barometric factor exp(-m g h / T) at the window height h.  With x = n/N,
-- F = A' x^2 exp(-B x^2), B = a N^2 (van der Weele's B).

local analysis = require "demon.analysis"

local M = {}

-- ** Tallies across resets ****************************************************
--
-- The engine starts its tallies afresh whenever particles or geometry
-- change (a new shaking strength, a particle added).  A tally keeps the
-- sums in Lua: collect() adds what the engine holds and resets it, so that
-- calling it before every change (and once at the end) loses nothing.

local tally = {}
tally.__index = tally

function M.tally(sim)
  local self = setmetatable({ sim = sim, time = {}, out = {}, names = {} }, tally)
  for i, sp in ipairs(sim:species()) do self.names[i] = sp.name end
  return self
end

local function add_into(dst, src)
  for i = 1, #src do dst[i] = (dst[i] or 0) + src[i] end
end

function tally:collect()
  local sim = self.sim
  for c = 1, #sim:counts() do
    self.time[c] = self.time[c] or {}
    self.out[c] = self.out[c] or { all = {} }
    local f = sim:flux{ compartment = c }
    add_into(self.time[c], f.time)
    add_into(self.out[c].all, f.out)
    if #self.names > 1 then
      for _, name in ipairs(self.names) do
        self.out[c][name] = self.out[c][name] or {}
        add_into(self.out[c][name], sim:flux{ compartment = c, species = name }.out)
      end
    end
  end
  sim:flux_reset()
end

-- Time at n and departures at n (index n + 1) for compartment c, of one
-- species or all.
function tally:compartment(c, species)
  local out = self.out[c] and self.out[c][species or "all"] or {}
  return self.time[c] or {}, out
end

-- The same summed over compartments (all, or the list `comps`): for
-- compartments that are alike, the pooled F(n) = out / time.
function tally:pooled(species, comps)
  local time, out = {}, {}
  if not comps then
    comps = {}
    for c = 1, #self.time do comps[c] = c end
  end
  for _, c in ipairs(comps) do
    local t, o = self:compartment(c, species)
    add_into(time, t)
    add_into(out, o)
  end
  return time, out
end

-- ** The lone particle on a saw-tooth floor ************************************
--
-- The saw-tooth floor sends a disk back with v_y' = 2 v0 - v_y: each bounce
-- adds 2 v0 to its speed whatever that speed is.  In a gas, collisions take
-- it away again; a disk alone in its compartment has no one to collide
-- with, and its horizontal velocity never changes (floor, ceiling and walls
-- keep v_x up to sign), so it heats without bound — exponentially once it
-- flies from floor to ceiling — until it happens to find the window,
-- which a slow v_x can put off indefinitely.  A real plate vibrating at
-- random phase gives a fast bead only ~ m v0^2 a bounce, not 2 m v0 |v|.
-- The guard caps that runaway: a particle alone in its compartment with
-- the energy to reach the ceiling (m v^2/2 + m g y > m g H) is taken out
-- and put back in the same compartment (at a random place, with a
-- Maxwellian velocity at `temperature`).  Each such kick is counted, with
-- the energy it changed (so the energy balance still closes), and the
-- tally is collected first.  Call check() often enough that a runaway
-- cannot go far between calls (every few flights: a few v0/g).

local guard = {}
guard.__index = guard

-- guard(sim, { temperature =, tally =, height = the box height })
function M.guard(sim, opts)
  assert(type(opts) == "table" and opts.temperature, "demon.gravity_flux.guard: temperature required")
  local mass = {}
  for _, sp in ipairs(sim:species()) do mass[sp.name] = sp.mass end
  local _, H = sim:box()
  return setmetatable({ sim = sim, height = opts.height or H, temperature = opts.temperature,
                        tally = opts.tally, mass = mass, g = sim:gravity(),
                        kicks = 0, energy = 0 }, guard)
end

-- The energy per unit mass of the grains in compartment c: v^2/2 + g y, and
-- their species (for a compartment of one grain, its own).
local function alone_energy(self, c)
  local p = self.sim:particles()
  for i = 1, #p.x do
    if p.compartment[i] == c then
      return 0.5 * (p.vx[i] ^ 2 + p.vy[i] ^ 2) + self.g * p.y[i], p.species[i]
    end
  end
end

-- Returns the number of particles kicked.  A grain put back with the
-- energy to reach the ceiling (placed high up) is drawn again, so that
-- after a check no lone grain has it.
function guard:check()
  local sim = self.sim
  local counts, kicked = sim:counts(), 0
  for c = 1, #counts do
    if counts[c].total == 1 then
      local e, species = alone_energy(self, c)
      local tries = 0
      while e > self.g * self.height and tries < 100 do
        if self.tally then self.tally:collect() end
        local before = sim:energy() + sim:potential_energy()
        sim:remove{ compartment = c }
        sim:add{ species = species, compartment = c, count = 1, temperature = self.temperature }
        self.energy = self.energy + sim:energy() + sim:potential_energy() - before
        if tries == 0 then
          self.kicks = self.kicks + 1
          kicked = kicked + 1
        end
        tries = tries + 1
        e = alone_energy(self, c)
      end
    end
  end
  return kicked
end

-- ** Fitting the flux function ************************************************
--
-- ln F(n) = c + p ln n - a n^2 is linear in (1, ln n, n^2): weighted least
-- squares over the populations with at least `min_out` departures, with
-- weight out[n] (a count of k departures gives ln F to about 1/sqrt(k)).
-- fit{ p = 2 } holds Eggers' exponent; without it p is fitted too;
-- fit{ a = 0 } fits a power law alone, ln F = c + p ln n, whose p is then
-- the local slope d ln F / d ln n over the populations seen.  fit{ q = 1 }
-- fits ln F = c + p ln n - a n instead (the barometric factor of a scale
-- height falling as 1/n, a sine plate's: scenarios/shaken.lua); then
-- B = a N^q, and the symmetric state of two compartments loses stability
-- where F'(N/2) = 0, at B = p 2^q / q (4 for Eggers' p = q = 2, 3 for
-- p = 3/2, q = 1).

-- Solve the small symmetric system A x = b (Gauss-Jordan with partial
-- pivoting); returns x and the inverse of A (for the errors).
local function solve(A, b)
  local n = #b
  local m = {}
  for i = 1, n do
    m[i] = {}
    for j = 1, n do m[i][j] = A[i][j] end
    for j = 1, n do m[i][n + j] = (i == j) and 1 or 0 end
    m[i][2 * n + 1] = b[i]
  end
  for col = 1, n do
    local piv = col
    for r = col + 1, n do if math.abs(m[r][col]) > math.abs(m[piv][col]) then piv = r end end
    m[col], m[piv] = m[piv], m[col]
    local d = m[col][col]
    if d == 0 then return nil end
    for j = 1, 2 * n + 1 do m[col][j] = m[col][j] / d end
    for r = 1, n do
      if r ~= col then
        local f = m[r][col]
        for j = 1, 2 * n + 1 do m[r][j] = m[r][j] - f * m[col][j] end
      end
    end
  end
  local x, inv = {}, {}
  for i = 1, n do
    x[i] = m[i][2 * n + 1]
    inv[i] = {}
    for j = 1, n do inv[i][j] = m[i][n + j] end
  end
  return x, inv
end

-- fit(time, out, { N =, p =, a =, q = 2, nmin =, nmax =, min_out = }) ->
--   { A =, a =, p =, q =, a_err =, p_err =, B = a N^q, B_err =, F = function(n), points =, chi2 =, dof = }
-- or nil and a message when too few populations have departures.
function M.fit(time, out, opts)
  opts = opts or {}
  local min_out, nmin = opts.min_out or 5, opts.nmin or 1
  local nmax = opts.nmax or (#time - 1)
  local fixed_p, fixed_a, q = opts.p, opts.a, opts.q or 2
  local rows = {}
  for n = math.max(1, nmin), nmax do
    local t, o = time[n + 1] or 0, out[n + 1] or 0
    if t > 0 and o >= min_out then
      local x, y = { 1 }, math.log(o / t)
      if fixed_p then y = y - fixed_p * math.log(n) else x[#x + 1] = math.log(n) end
      if fixed_a then y = y + fixed_a * n ^ q else x[#x + 1] = -n ^ q end
      rows[#rows + 1] = { w = o, x = x, y = y }
    end
  end
  local k = 1 + (fixed_p and 0 or 1) + (fixed_a and 0 or 1)
  if #rows <= k then return nil, "too few populations with departures to fit" end
  local A, b = {}, {}
  for i = 1, k do A[i] = {}; b[i] = 0; for j = 1, k do A[i][j] = 0 end end
  for _, r in ipairs(rows) do
    for i = 1, k do
      b[i] = b[i] + r.w * r.x[i] * r.y
      for j = 1, k do A[i][j] = A[i][j] + r.w * r.x[i] * r.x[j] end
    end
  end
  local coef, inv = solve(A, b)
  if not coef then return nil, "singular fit" end
  local chi2 = 0
  for _, r in ipairs(rows) do
    local yhat = 0
    for i = 1, k do yhat = yhat + coef[i] * r.x[i] end
    chi2 = chi2 + r.w * (r.y - yhat) ^ 2
  end
  -- Departures come in bursts (a grain goes back and forth through the
  -- window), so the counts are over-dispersed: the errors are scaled by
  -- the reduced chi^2 when it exceeds 1 rather than taken as Poisson.
  local scale = math.max(1, chi2 / (#rows - k))
  local ip = not fixed_p and 2 or nil
  local ia = not fixed_a and k or nil
  local p = fixed_p or coef[ip]
  local a = fixed_a or coef[ia]
  local res = { A = math.exp(coef[1]), p = p, a = a, q = q, points = #rows, chi2 = chi2, dof = #rows - k,
                a_err = ia and math.sqrt(inv[ia][ia] * scale) or 0,
                p_err = ip and math.sqrt(inv[ip][ip] * scale) or 0 }
  if opts.N then res.B = a * opts.N ^ q; res.B_err = res.a_err * opts.N ^ q end
  res.F = function(n) return res.A * n ^ p * math.exp(-a * n ^ q) end
  return res
end

-- ** The flux model for two compartments ***************************************
--
-- dn/dt = F(N - n) - F(n) for the left population n.  Its fixed points on
-- 0 < n < N, found as sign changes on a fine grid then by bisection; a
-- fixed point is stable where F(N - n) - F(n) falls through zero.  With
-- F = A n^p exp(-a n^2) the symmetric point loses stability (a pitchfork)
-- at B = a N^2 = 2 p: for Eggers' p = 2, at B = 4.

function M.fixed_points(F, N)
  local G = function(n) return F(N - n) - F(n) end
  local roots, steps = {}, 4000
  local function bisect(lo, hi)
    local glo = G(lo)
    for _ = 1, 200 do
      local mid = 0.5 * (lo + hi)
      local gm = G(mid)
      if (gm > 0) == (glo > 0) then lo, glo = mid, gm else hi = mid end
    end
    return 0.5 * (lo + hi)
  end
  local h = N / steps
  local prev = G(h * 0.5)
  for i = 1, steps - 1 do
    local n = h * (i + 0.5)
    local g = G(n)
    if (g > 0) ~= (prev > 0) or g == 0 then
      local r = bisect(n - h, n)
      roots[#roots + 1] = { n = r, eps = analysis.asymmetry_of(N, r), stable = prev > g }
    end
    prev = g
  end
  return roots
end

-- ** k compartments: van der Weele's model ***********************************
--
-- x_j the fraction in compartment j (sum 1), F(x) = x^p exp(-B x^2), and
-- dx_j/dt = sum over the neighbours i of j of F(x_i) - F(x_j): in a row
-- the end compartments have one neighbour, in a ring every one has two.

local function rates(x, B, p, ring)
  local k, F, d = #x, {}, {}
  for j = 1, k do F[j] = x[j] ^ p * math.exp(-B * x[j] * x[j]) end
  for j = 1, k do
    local s = 0
    local l, r = j - 1, j + 1
    if ring then l = (l - 1) % k + 1; r = (r - 1) % k + 1 end
    if l >= 1 and l ~= j then s = s + F[l] - F[j] end
    if r <= k and r ~= j and not (ring and k == 2 and r == l) then s = s + F[r] - F[j] end
    d[j] = s
  end
  return d
end

-- Relax x (changed in place) to a steady state of the model: RK4 with a
-- step of a fraction of the fastest local rate 1/|F'(x_j)| (the model is
-- stiff: a big cluster leaks far more slowly than a dilute box), until
-- nothing moves by more than tol per unit time (or `steps` steps).
function M.relax(x, B, p, ring, steps, tol)
  p, steps, tol = p or 2, steps or 100000, tol or 1e-12
  local k = #x
  for _ = 1, steps do
    local fast = 0
    for j = 1, k do
      local xj = x[j]
      local dF = xj > 0 and math.abs((p - 2 * B * xj * xj) * xj ^ (p - 1) * math.exp(-B * xj * xj)) or 0
      fast = math.max(fast, dF)
    end
    local dt = 0.25 / (4 * fast + 1e-300)
    local k1 = rates(x, B, p, ring)
    local y = {}
    for j = 1, k do y[j] = x[j] + 0.5 * dt * k1[j] end
    local k2 = rates(y, B, p, ring)
    for j = 1, k do y[j] = x[j] + 0.5 * dt * k2[j] end
    local k3 = rates(y, B, p, ring)
    for j = 1, k do y[j] = x[j] + dt * k3[j] end
    local k4 = rates(y, B, p, ring)
    local moved = 0
    for j = 1, k do
      local dx = dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j])
      x[j] = math.max(0, x[j] + dx)
      moved = math.max(moved, math.abs(dx) / dt)
    end
    if moved < tol then break end
  end
  return x
end

-- hysteresis{ k =, B = { b1, b2, ... }, p = 2, ring = false, start = "cluster" | "uniform", kick = 1e-3 }
--   -> list of { B =, max = the largest fraction, x = {...} } along the list
-- of B values, each relaxed from the state the previous one left (with a
-- small deterministic perturbation, so that an unstable uniform state is
-- left as it would be by noise).
function M.hysteresis(t)
  local k, p, kick = t.k, t.p or 2, t.kick or 1e-3
  local x = {}
  for j = 1, k do x[j] = 1 / k end
  if t.start == "cluster" then
    for j = 1, k do x[j] = 0.01 / (k - 1) end
    x[(k + 1) // 2] = 0.99
  end
  local result = {}
  for i, B in ipairs(t.B) do
    for j = 1, k do x[j] = x[j] * (1 + kick * math.sin(12.9898 * (i * k + j))) end
    local s = 0
    for j = 1, k do s = s + x[j] end
    for j = 1, k do x[j] = x[j] / s end
    M.relax(x, B, p, t.ring)
    local mx = 0
    for j = 1, k do mx = math.max(mx, x[j]) end
    local copy = {}
    for j = 1, k do copy[j] = x[j] end
    result[i] = { B = B, max = mx, x = copy }
  end
  return result
end

return M
