-- SPDX-License-Identifier: GPL-3.0-or-later
-- flips.lua — the mean time between flips where brute force sees none:
-- forward flux sampling (FFS) of the passage from one asymmetric state of
-- the demon to the other.
--
--   local flips = require "demon.flips"
--   local r = flips.sample { sim = sim, h = 0.08, crossings = 50, trials = 100,
--                            angle = 1e-9, seed = 1, folder = "out/ffs/N=800" }
--   print(r.tau, r.tau_err)            -- collisions per particle
--
-- The flip is the one of demon.analysis.flips (scenarios/paper/fig3.lua):
-- the system enters well A when eps < -h, well B when eps > +h, and a
-- flip is leaving one well and reaching the other, eps sampled every
-- `every` collisions per particle.  By the left-right symmetry both wells
-- are one: the coordinate is lambda = -w eps, w = -1 or +1 the sign of the
-- well last visited, so lambda <= -h is "in the well it came from" and
-- lambda >= +h "reached the other one".
--
-- The rate of flips is k = Phi x P(lambda_n | lambda_0): Phi, the flux
-- through the first interface lambda_0 (a first crossing after a visit to
-- the well, per collision per particle, from a plain run: the flux stage,
-- which flips as a brute-force run does and goes on in the new well);
-- P, the product over the interfaces of the probabilities p_i that a
-- trajectory started at lambda_i reaches lambda_{i+1} before it falls
-- back to lambda <= -h.  Each trial starts from a stored crossing state of
-- the stage before, an exact copy (sim:copy) perturbed by rotating every
-- velocity by angle x a Gaussian from a generator of its own seed
-- (sim:perturb: the saw-tooth walls are deterministic, the rotation is
-- what makes branches of one state independent).  The mean residence in a
-- well, the brute-force "total time / flips", is tau = 1 / k.
--
-- The interfaces are placed as the stages go, as adaptive multilevel
-- splitting places its levels: every trial of a stage runs until it falls
-- back to the well or reaches lambda_i + step (or +h); lambda_{i+1} is the
-- highest level at least `target` of the trials reached (on the lattice of
-- eps, steps of 1/N); the trials that reached it are then run once more,
-- from the same copy and the same seed — bit for bit the same trajectory —
-- up to their first sample at or beyond it, whose state starts the next
-- stage.  The last interface is +h: the other well.
--
-- Errors: the standard error propagation of FFS (Allen, Frenkel and
-- ten Wolde 2006, with independent trials): (d tau/tau)^2 = 1/K +
-- sum_i (1 - p_i)/(p_i M_i); and a bootstrap over the first-stage
-- crossings, which also sees that the trials that descend from one
-- crossing are not independent: each replicate draws K crossings with
-- replacement (their waiting times with them, for Phi) and weighs every
-- trial of every stage by the number of times its ancestor was drawn.
-- tau_err is the bootstrap's standard deviation of tau (log_err that of
-- ln tau), err_formula the propagation's.
--
-- With a core deeper than h (the wells of large N, which the system hardly
-- ever leaves as far as -h), the trials fall back to, and the flux leaves,
-- lambda <= -core; a flip of h that returns to -h before it has visited
-- the new well's core is then not counted, and M trials from the last
-- stage's states (at +h) measure how often that happens, r: tau = (1 - r)
-- x 1/(flux P) (tau_core is 1/(flux P); the error of r is added).
--
-- Resumable: with `folder`, each stage is saved there when it ends (its
-- numbers in stage_I.lua, its crossing states with sim:save), with the
-- parameters; a run started again with the same parameters loads the
-- stages done and goes on from them, bit for bit as if it had not
-- stopped (other parameters are refused, naming the folder).

local demon = require "demon"
local atomic = require "demon.atomic"
local sys = require "demon.sys"

local M = {}

local function fail(fn, fmt, ...) error("demon.flips." .. fn .. ": " .. string.format(fmt, ...), 3) end

-- ** A small generator of its own, for the bootstrap (splitmix64) ****************

local function generator(seed)
  local x = seed * 0x9E3779B97F4A7C15 + 0x632BE59BD9B4E019
  return function(n)                    -- a whole number in 1..n
    x = x + 0x9E3779B97F4A7C15
    local z = x
    z = (z ~ (z >> 30)) * 0xBF58476D1CE4E5B9
    z = (z ~ (z >> 27)) * 0x94D049BB133111EB
    z = z ~ (z >> 31)
    return (z >> 11) % n + 1
  end
end

-- ** The parameters ****************************************************************

local defaults = { every = 1, crossings = 50, trials = 100, target = 0.2, angle = 1e-9, seed = 1,
                   bootstrap = 1000, max_stages = 60 }
local keys = { sim = true, h = true, core = true, first = true, step = true, folder = true, progress = true,
               every = true, crossings = true, trials = true, target = true, angle = true, seed = true,
               bootstrap = true, max_stages = true }

local function positive(fn, o, k)
  if type(o[k]) ~= "number" or not (o[k] > 0) or o[k] ~= o[k] or o[k] == math.huge then
    fail(fn, "%s: expected a finite number > 0, got %s", k, tostring(o[k]))
  end
end
local function whole(fn, o, k, least)
  if math.type(o[k]) ~= "integer" and not (type(o[k]) == "number" and o[k] == math.floor(o[k])) or o[k] < least then
    fail(fn, "%s: expected a whole number >= %d, got %s", k, least, tostring(o[k]))
  end
  o[k] = math.tointeger(o[k])
end

local function options(given)
  local fn = "sample"
  if type(given) ~= "table" then fail(fn, "expected a table of options, got %s", type(given)) end
  for k in pairs(given) do
    if not keys[k] then fail(fn, "unknown key '%s'", tostring(k)) end
  end
  local o = {}
  for k, v in pairs(defaults) do o[k] = v end
  for k, v in pairs(given) do o[k] = v end
  if getmetatable(o.sim) == nil or type(o.sim.asymmetry) ~= "function" then
    fail(fn, "sim: expected a demon.sim, got %s", type(o.sim))
  end
  positive(fn, o, "h")
  if o.h >= 0.5 then fail(fn, "h: expected a number below 1/2 (eps lies in [-1/2, 1/2]), got %g", o.h) end
  positive(fn, o, "every"); positive(fn, o, "target"); positive(fn, o, "angle")
  if o.target >= 1 then fail(fn, "target: expected a probability below 1, got %g", o.target) end
  whole(fn, o, "crossings", 2); whole(fn, o, "trials", 2); whole(fn, o, "seed", 0)
  whole(fn, o, "bootstrap", 0); whole(fn, o, "max_stages", 1)
  o.core = o.core or o.h
  if type(o.core) ~= "number" or not (o.core >= o.h and o.core < 0.5) then
    fail(fn, "core: expected a number from h (%g) to 1/2, got %s", o.h, tostring(o.core))
  end
  o.first = o.first or (o.core > o.h and -o.core + (o.core - o.h) / 5 or -o.h / 2)
  if type(o.first) ~= "number" or not (o.first > -o.core and o.first < o.h) then
    fail(fn, "first: expected the first interface between -core and +h (%g, %g), got %s", -o.core, o.h,
         tostring(o.first))
  end
  -- The wells are entered strictly beyond h, as demon.analysis.flips has
  -- it (eps > h, eps < -h): on the lattice of eps (steps of 1/N > 1e-6)
  -- lambda >= h + 1e-9 is lambda > h.  The core alike.
  o.edge, o.core_edge = o.h + 1e-9, o.core + 1e-9
  o.step = o.step or o.h / 2
  positive(fn, o, "step")
  if o.progress == true then
    o.progress = function(line) io.stderr:write(line, "\n") end
  elseif o.progress ~= nil and type(o.progress) ~= "function" then
    fail(fn, "progress: expected true or a function(line), got %s", type(o.progress))
  end
  o.N = o.sim:count()
  return o
end

-- ** The coordinate ******************************************************************

-- The well eps is in (-1, +1), or nil between the wells.
local function well_of(eps, h)
  if eps <= -h then return -1 elseif eps >= h then return 1 end
  return nil
end

-- One look at the system `every` collisions per particle on.
local function step(sim, every) sim:run { per_particle = every } end

-- ** Saving and loading the stages ***************************************************

local function serialise(v, out)
  local t = type(v)
  if t == "number" then
    out[#out + 1] = math.type(v) == "integer" and string.format("%d", v)
                    or (v ~= v and "0/0") or (v == math.huge and "math.huge") or (v == -math.huge and "-math.huge")
                    or string.format("%.17g", v)
  elseif t == "string" then out[#out + 1] = string.format("%q", v)
  elseif t == "boolean" then out[#out + 1] = tostring(v)
  elseif t == "table" then
    out[#out + 1] = "{"
    local ks = {}
    for k in pairs(v) do ks[#ks + 1] = k end
    table.sort(ks, function(a, b)
      if type(a) == type(b) then return a < b end
      return type(a) == "number"
    end)
    for _, k in ipairs(ks) do
      if type(k) == "number" then out[#out + 1] = "[" .. k .. "]=" else out[#out + 1] = k .. "=" end
      serialise(v[k], out)
      out[#out + 1] = ","
    end
    out[#out + 1] = "}"
  end
  return out
end

local function write_table(path, t)
  local ok, why = atomic.write(path, "return " .. table.concat(serialise(t, {})) .. "\n")
  if not ok then fail("sample", "%s", why) end
end

local function read_table(path)
  local f = io.open(path, "r")
  if not f then return nil end
  local text = f:read("a")
  f:close()
  local chunk, why = load(text, "=" .. path, "t", { math = { huge = math.huge } })
  if not chunk then fail("sample", "%s is corrupt (%s): delete the folder to start afresh", path, why) end
  return chunk()
end

-- What a saved run must share with this one to be continued.
local function signature(o)
  return { N = o.N, h = o.h, core = o.core, first = o.first, step = o.step, every = o.every, crossings = o.crossings,
           trials = o.trials, target = o.target, angle = o.angle, seed = o.seed,
           start = string.format("%.17g %d", o.sim:per_particle(), o.sim:collisions()) }
end

local function check_signature(o)
  if not o.folder then return end
  local ok, why = sys.mkdir(o.folder)
  if not ok then fail("sample", "cannot make the folder %s: %s", o.folder, tostring(why)) end
  local path = o.folder .. "/params.lua"
  local want = signature(o)
  local have = read_table(path)
  if have then
    for k, v in pairs(want) do
      if have[k] ~= v then
        fail("sample", "%s holds another run (%s = %s there, %s here): give another folder, or delete it to start afresh",
             o.folder, k, tostring(have[k]), tostring(v))
      end
    end
  else
    write_table(path, want)
  end
end

local function sim_of(state)
  if not state.sim then state.sim = demon.load(state.path) end
  return state.sim
end

local function close_states(st)
  for _, s in ipairs(st.states) do
    if s.sim then s.sim:close() end
    s.sim = nil
  end
end

local function state_path(o, stage, k) return string.format("%s/stage_%d_%d.dmn", o.folder, stage, k) end

-- The state files of a stage, once the next one is saved (its numbers stay).
local function remove_states(o, index, st)
  if not o.folder then return end
  for k = 1, #st.states do os.remove(state_path(o, index, k)) end
end

-- Save a stage: its numbers, then its states (the numbers file last: a
-- stage is there once its numbers are).
local function save_stage(o, index, st)
  if not o.folder then return end
  for k, s in ipairs(st.states) do sim_of(s):save(state_path(o, index, k)) end
  local plain = {}
  for k, v in pairs(st) do if k ~= "states" then plain[k] = v end end
  plain.wells, plain.roots = {}, {}
  for k, s in ipairs(st.states) do plain.wells[k], plain.roots[k] = s.w, s.root end
  write_table(string.format("%s/stage_%d.lua", o.folder, index), plain)
end

-- A loaded stage's states are read from their files when a trial needs
-- them (sim_of): of the stages done, only the last one's are.
local function load_stage(o, index)
  if not o.folder then return nil end
  local st = read_table(string.format("%s/stage_%d.lua", o.folder, index))
  if not st then return nil end
  st.states = {}
  for k = 1, #st.wells do
    st.states[k] = { path = state_path(o, index, k), w = st.wells[k], root = st.roots[k] }
  end
  st.wells, st.roots = nil, nil
  return st
end

local returns                                     -- below

-- ** The flux stage ******************************************************************

-- Run the sim until it has crossed lambda_0 out of its well's core
-- `crossings` times.  Time counts from the first visit of a core.  Returns the stage:
-- lambda (lambda_0), states (copies at the crossings, with their well w
-- and root = their own number), times (collisions per particle since the
-- start at each crossing), waits (since the crossing before), time,
-- flips (seen on the way), collisions.
local function flux_stage(o)
  local sim, h, lam0 = o.sim, o.edge, o.first
  local c0 = sim:collisions()
  local w = well_of(sim:asymmetry(), o.core_edge)
  while not w do
    step(sim, o.every)
    w = well_of(sim:asymmetry(), o.core_edge)
  end
  local t0 = sim:per_particle()
  local st = { lambda = lam0, states = {}, times = {}, waits = {}, flips = 0 }
  local armed, last = true, 0
  while #st.states < o.crossings do
    step(sim, o.every)
    local eps = sim:asymmetry()
    local v = well_of(eps, h)
    if v and v ~= w then                       -- the other well reached: a flip
      st.flips, w = st.flips + 1, v
    end
    if -w * eps <= -o.core_edge then armed = true end
    if armed and -w * eps >= lam0 then
      local t = sim:per_particle() - t0
      local k = #st.states + 1
      st.states[k] = { sim = sim:copy(), w = w, root = k }
      st.times[k], st.waits[k] = t, t - last
      last, armed = t, false
      if o.progress and (k % 10 == 0 or k == o.crossings) then
        o.progress(string.format("flips N=%d: flux stage, %d/%d crossings of lambda_0 = %.4f in %.0f coll./particle (%d flips)",
                                 o.N, k, o.crossings, lam0, t, st.flips))
      end
    end
  end
  st.time = last
  st.collisions = sim:collisions() - c0
  return st
end

-- ** A stage of trials ***************************************************************

-- One trial from a state: a copy perturbed with `seed`, run until lambda
-- <= -core (fallen back: returns top, nil) or lambda >= hi (returns top and
-- the sim there).  top is the highest lambda seen.  cost: collisions.
local function trial(o, start, seed, hi)
  local s = sim_of(start):copy()
  s:perturb { seed = seed, angle = o.angle }
  local c0 = s:collisions()
  local lam = -start.w * s:asymmetry()
  local top = lam
  while lam > -o.core_edge and lam < hi do
    step(s, o.every)
    lam = -start.w * s:asymmetry()
    if lam > top then top = lam end
  end
  local cost = s:collisions() - c0
  if lam >= hi then return top, s, cost end
  s:close()
  return top, nil, cost
end

-- The seed of trial j of stage i: distinct for every (seed, stage, trial).
local function trial_seed(o, i, j) return (o.seed * 1000 + i) * 1000003 + j end

-- The next interface: the highest lattice level (eps = (N - 2n)/(2N), steps
-- of 1/N) that at least target x M of the tops reach, above lambda_i,
-- at most cap.
local function next_level(o, tops, lam, cap)
  local sorted = {}
  for j, t in ipairs(tops) do sorted[j] = t end
  table.sort(sorted, function(a, b) return a > b end)
  local need = math.max(1, math.ceil(o.target * #tops))
  local q = sorted[need]
  if q >= cap then return cap end
  local grid = 1 / o.N
  local above = lam + grid * 0.5
  if q < above then return nil end                 -- fewer than target x M rose at all
  return q
end

-- Stage i + 1 from stage i (its states): M trials, the next interface,
-- and the crossing states there.  Returns the new stage's record:
-- lambda (its interface), from (lambda_i), trials, successes, p, parents
-- (the state of stage i each trial started from), success (1/0 per
-- trial), states, collisions.
local function trial_stage(o, i, prev)
  local M, lam = o.trials, prev.lambda
  local cap = math.min(o.edge, lam + o.step)
  local tops, cost, parents = {}, 0, {}
  for j = 1, M do
    local k = (j - 1) % #prev.states + 1
    parents[j] = k
    local top, s, c = trial(o, prev.states[k], trial_seed(o, i, j), cap)
    if s then s:close() end
    tops[j], cost = top, cost + c
    if o.progress and (j % 25 == 0 or j == M) then
      o.progress(string.format("flips N=%d: stage %d from lambda = %.4f, %d/%d trials", o.N, i, lam, j, M))
    end
  end
  local level = next_level(o, tops, lam, cap)
  local st = { from = lam, trials = M, parents = parents, success = {}, states = {}, tops = tops }
  if not level then                                  -- no level: the lowest step above, p from the tops
    level = math.min(cap, lam + 1 / o.N)
  end
  st.lambda = level
  local ok = 0
  for j = 1, M do
    st.success[j] = 0
    if tops[j] >= level then
      local start = prev.states[parents[j]]
      local _, s, c = trial(o, start, trial_seed(o, i, j), level)
      if not s then
        fail("sample", "trial %d of stage %d did not repeat its trajectory (not deterministic)", j, i)
      end
      cost = cost + c
      ok = ok + 1
      st.success[j] = 1
      st.states[#st.states + 1] = { sim = s, w = start.w, root = start.root }
    end
  end
  st.successes, st.p, st.collisions = ok, ok / M, cost
  if o.progress then
    o.progress(string.format("flips N=%d: stage %d: lambda %.4f -> %.4f, p = %d/%d", o.N, i, lam, level, ok, M))
  end
  return st
end

-- ** Quick returns, with a core ********************************************************

-- With a core deeper than h, a flip counted from the core (the trials fall
-- back to it) is a flip of h; but a system that has just reached +h may
-- go back to -h before it visits the new well's core: a flip of h that the
-- core does not count.  From the states of the last stage (just at +h),
-- `trials` trials run until they reach the new well's core (lambda >= core:
-- settled) or fall back to the old well (lambda <= -h: a quick return).
-- Returns { trials =, returns =, collisions = } (no trials when core = h:
-- then +h is the new well's core).  Saved as return.lua.
returns = function(o, last)
  local none = { trials = 0, returns = 0, collisions = 0 }
  if o.core <= o.h or #last.states == 0 or last.lambda < o.edge then return none end
  local path = o.folder and o.folder .. "/return.lua"
  local saved = path and read_table(path)
  if saved then return saved end
  local back = { trials = o.trials, returns = 0, collisions = 0 }
  for j = 1, o.trials do
    local start = last.states[(j - 1) % #last.states + 1]
    local s = sim_of(start):copy()
    s:perturb { seed = trial_seed(o, 999, j), angle = o.angle }
    local c0 = s:collisions()
    local x = -start.w * s:asymmetry()         -- lambda: >= core in the new well's core
    while x < o.core_edge and x > -o.edge do
      step(s, o.every)
      x = -start.w * s:asymmetry()
    end
    if x <= -o.edge then back.returns = back.returns + 1 end
    back.collisions = back.collisions + s:collisions() - c0
    s:close()
  end
  if o.progress then
    o.progress(string.format("flips N=%d: quick returns from +h: %d/%d", o.N, back.returns, back.trials))
  end
  if path then write_table(path, back) end
  return back
end

-- ** The estimate and its errors *****************************************************

local function estimate(o, stages)
  local flux = stages[0]
  local K = #flux.times
  local phi = K / flux.time
  local P, rel2 = 1, 1 / K
  for i = 1, #stages do
    local st = stages[i]
    P = P * st.p
    if st.p > 0 then rel2 = rel2 + (1 - st.p) / (st.p * st.trials) end
  end
  local r = { flux = phi, probability = P, K = K, flux_time = flux.time }
  r.tau = P > 0 and 1 / (phi * P) or math.huge
  r.err_formula = r.tau * math.sqrt(rel2)
  -- the bootstrap over the first crossings: each trial weighed by its root's draws
  local roots = {}                 -- per stage, the root of every trial
  for i = 1, #stages do
    local prev, st = stages[i - 1], stages[i]
    roots[i] = {}
    for j = 1, st.trials do roots[i][j] = prev.states[st.parents[j]].root end
  end
  local draw = generator(o.seed + 7919)
  local taus, logs = {}, {}
  for _ = 1, o.bootstrap do
    local times, mult = 0, {}
    for _ = 1, K do
      local k = draw(K)
      mult[k] = (mult[k] or 0) + 1
      times = times + flux.waits[k]
    end
    local rate = K / times
    for i = 1, #stages do
      local n, s = 0, 0
      for j, rt in ipairs(roots[i]) do
        local m = mult[rt] or 0
        n, s = n + m, s + m * stages[i].success[j]
      end
      rate = n > 0 and rate * s / n or 0
    end
    if rate > 0 then
      taus[#taus + 1] = 1 / rate
      logs[#logs + 1] = math.log(1 / rate)
    end
  end
  local function sd(list)
    if #list < 2 then return 0 / 0 end
    local m = 0
    for _, v in ipairs(list) do m = m + v end
    m = m / #list
    local s = 0
    for _, v in ipairs(list) do s = s + (v - m) ^ 2 end
    return math.sqrt(s / (#list - 1))
  end
  r.tau_err, r.log_err = sd(taus), sd(logs)
  r.bootstrap_lost = o.bootstrap - #taus        -- replicates with a stage of no success
  return r
end

-- ** The whole run *******************************************************************

function M.sample(given)
  local o = options(given)
  check_signature(o)
  local stages = {}
  stages[0] = load_stage(o, 0)
  if stages[0] then
    if o.progress then o.progress(string.format("flips N=%d: flux stage loaded from %s", o.N, o.folder)) end
  else
    stages[0] = flux_stage(o)
    save_stage(o, 0, stages[0])
  end
  local i = 0
  while stages[i].lambda < o.edge do
    if i >= o.max_stages then
      fail("sample", "no passage after %d stages (lambda %.4f of %.4f): raise target or step", i, stages[i].lambda, o.h)
    end
    local st = load_stage(o, i + 1)
    if st then
      if o.progress then o.progress(string.format("flips N=%d: stage %d loaded", o.N, i + 1)) end
    else
      st = trial_stage(o, i + 1, stages[i])
      save_stage(o, i + 1, st)
    end
    close_states(stages[i])
    remove_states(o, i, stages[i])                 -- only the last stage's are needed to go on
    i = i + 1
    stages[i] = st
    if st.successes == 0 then break end             -- nothing goes on: P = 0 at this depth
  end
  local r = estimate(o, stages)
  local back = returns(o, stages[i])
  close_states(stages[i])
  remove_states(o, i, stages[i])
  -- each flip from a core is followed by 0, 1, 2, ... quick returns (a
  -- geometric number, of mean r / (1 - r)): the flips of h are 1 / (1 - r)
  -- times as many, and their mean time 1 - r times as long
  local q = back.trials > 0 and back.returns / back.trials or 0
  r.tau_core, r.return_p, r.return_trials = r.tau, q, back.trials
  if q > 0 then
    local rel_q2 = q / ((1 - q) * back.trials)          -- var(1 - q) / (1 - q)^2
    r.tau = r.tau_core * (1 - q)
    r.tau_err = r.tau * math.sqrt((r.tau_err / r.tau_core) ^ 2 + rel_q2)
    r.err_formula = r.tau * math.sqrt((r.err_formula / r.tau_core) ^ 2 + rel_q2)
    r.log_err = math.sqrt(r.log_err ^ 2 + rel_q2)
  end
  r.h, r.core, r.first, r.every, r.angle, r.N = o.h, o.core, o.first, o.every, o.angle, o.N
  r.stages = {}
  local cost = stages[0].collisions or 0
  for k = 1, i do
    local st = stages[k]
    r.stages[k] = { from = st.from, lambda = st.lambda, trials = st.trials, successes = st.successes, p = st.p,
                    collisions = st.collisions }
    cost = cost + st.collisions
  end
  r.flux_flips, r.flux_collisions = stages[0].flips, stages[0].collisions
  cost = cost + back.collisions
  r.collisions = cost
  r.per_particle = 2 * cost / o.N
  r.complete = stages[i].lambda >= o.edge and stages[i].successes > 0
  return r
end

-- What a brute-force run would cost for the same precision: the relative
-- error 1/sqrt(flips) of total time / flips needs (rel)^-2 flips, each
-- tau collisions per particle (N/2 collisions each).
function M.brute_cost(tau, rel, N) return tau / (rel * rel) * N / 2 end

return M
