-- SPDX-License-Identifier: GPL-3.0-or-later
-- ffs.lua — one forward-flux-sampling estimate of the mean time between
-- flips of the Maxwell demon (demon.flips): the unit of work of
-- scenarios/paper/flips.lua, and of any sweep.
--
--   demon scenarios/paper/ffs.lua N=1200 h=0.16 seed=1 [core=0.28] [first=-0.25] [angle=1e-9] [crossings=50]
--         [trials=100] [target=0.2] [warm=1000] [every=1] [ratio=3] [states=DIR] [out=FILE]
--   demon sweep scenarios/paper/ffs.lua --grid N=900:1500:100 --set h=0.15 --seeds 2
--
-- The paper's system (demon.paper: m1/m2 = ratio, alpha = 0.9, ...) with
-- this seed runs `warm` collisions per particle to leave the symmetric
-- start; then FFS between the wells eps <= -h and eps >= +h, eps looked at
-- every `every` collisions per particle (the flip of demon.analysis.flips
-- on a series sampled so).  h = 0 measures it first: h = eps*/2, eps* the
-- most probable |eps| (demon.analysis.most_probable) of a further `well`
-- collisions per particle, sampled each one (the system stays in one well
-- there from N = 900 on).  core > h makes the well the trials fall back
-- to, and the flux leaves, the deeper eps <= -core (where the well is deep,
-- so that the flux stage sees many exits); first is the first interface
-- (auto: demon.flips' default); with h = 0 they are measured too (below).  The stages are saved, as they end, in a folder
-- of their own under `states` named by the run's parameters, so that a run
-- killed and started again goes on from its last stage (bit for bit); a
-- sweep's task resumes so too.  A progress line per stage on standard
-- error.
-- Writes `out` (default out/ffs/N=..._seed=....dat): a header with every
-- parameter and the estimate (tau = 1 / (flux x P) in collisions per
-- particle, times 1 - return_p with a core: see demon.flips; tau_err its
-- bootstrap error over the first crossings,
-- tau_err_formula the standard propagation, log_err the bootstrap's error of
-- ln tau, the cost in collisions), one row per interface: stage, from (lambda_i),
-- lambda (lambda_{i+1}), trials, successes, p, collisions.

local paper = require "demon.paper"
local flips = require "demon.flips"
local columns = require "demon.columns"
local analysis = require "demon.analysis"
local measure = require "demon.measure"
local args = require "demon.args"

local words = args.task_words(arg)          -- a task of demon sweep: its values too

-- A guess only (the cost is what the estimate finds out): the warm-up,
-- and about 300 trials of 100 collisions per particle a stage over five
-- stages, at 8e5 collisions a second of one core.
local RATE = 8e5
local function estimate(o)
  local cpp = 2 * o.warm + 5 * 300 * 100 * o.trials / 100
  return o.N / 2 * cpp / RATE, 2e7 + 2 * o.crossings * 400 * o.N
end

local opt = args.parse(words, {
  about = "One forward-flux-sampling estimate of the mean time between flips of the demon (demon.flips).",
  keys = {
    { "N", 1200, "the number of grains", args.whole(2) },
    { "ratio", 3, "the mass ratio m1/m2", args.positive },
    { "seed", 1, "the seed of the system and of the perturbations", args.whole(0) },
    { "h", 0, "the wells: eps <= -h, eps >= +h (0: eps*/2, measured)", args.nonnegative },
    { "wells", "half", "with h = 0: half (h = eps*/2, the core at m) or well (h = core = m - s, " ..
      "first at -h + first_s s; m, s the mean and spread of |eps| in the well)", args.choice { "half", "well" } },
    { "first_s", 0.5, "with wells=well, the first interface this many s above -h", args.positive },
    { "core", 0, "the well the trials fall back to: lambda <= -core (0: h)", args.nonnegative },
    { "first", "auto", "the first interface lambda_0 (auto: demon.flips' default)",
      { what = "a number or auto", read = function(w) if w == "auto" then return w end return tonumber(w) end } },
    { "angle", 1e-9, "the scale of the rotations that make branches part (radians)", args.positive },
    { "crossings", 50, "first-interface crossings collected", args.whole(2) },
    { "trials", 100, "trials per interface", args.whole(2) },
    { "target", 0.2, "the crossing probability an interface is placed for", args.fraction },
    { "warm", 1000, "collisions per particle before sampling", args.nonnegative },
    { "well", 3000, "collisions per particle of the run that measures the well when h = 0", args.positive },
    { "every", 1, "collisions per particle between two looks at eps", args.positive },
    { "states", "out/ffs_states", "the folder of the stages (for resuming)", args.text },
    { "out", "out/ffs/N=..._seed=....dat", "the result file", args.text },
  },
  cost = "unknown before it runs (it grows slowly with the flip time): about 1-3 min of one core at N = 1200",
  estimate = estimate,
})

local sys = { N = opt.N, ratio = opt.ratio, seed = opt.seed }
local out = opt.given.out and opt.out or string.format("out/ffs/N=%d_seed=%d.dat", opt.N, opt.seed)
if not opt.given.out then paper.mkdir("out/ffs") end
local sim = paper.system(sys)
sim:run { per_particle = opt.warm }

-- The well, measured when h = 0: eps* (h = eps*/2) and, unless core and
-- first are given, the mean m and the spread s of |eps| in it: core = m,
-- first = -(m - s).  (From N = 900 on the wells are so deep that h lies
-- 3-6 s above the bottom: the system hardly ever leaves eps <= -h, and
-- the flux stage counts exits from the core instead.)
local h, star, core, first = opt.h, nil, opt.core, opt.first ~= "auto" and opt.first or nil
if h == 0 then
  local rec = measure.series(sim)
  sim:run { per_particle = opt.well, every = 1, call = function() rec:sample() end }
  star = analysis.most_probable(rec:distribution())
  if star == 0 then
    io.stderr:write(string.format("ffs.lua: N = %d has eps* = 0 (no asymmetric state): give h=\n", opt.N))
    os.exit(2)
  end
  h = star / 2
  local m, m2 = 0, 0
  for _, e in ipairs(rec.eps) do m, m2 = m + math.abs(e), m2 + e * e end
  m, m2 = m / #rec.eps, m2 / #rec.eps
  local sd = math.sqrt(math.max(0, m2 - m * m))
  if opt.wells == "well" then                 -- the wells the system visits: within 1 s of m
    h = math.max(h, m - sd)
    core = h
    if not first then first = -h + opt.first_s * sd end
  else
    if core == 0 then core = math.max(h, m) end
    if not first then first = -math.max(h, m - sd) end
  end
  if first <= -core then first = nil end
end
if core == 0 then core = h end

local folder = string.format("%s/N=%d_ratio=%s_seed=%d_h=%.6f_core=%.6f_first=%s_angle=%g_K=%d_M=%d_target=%g_warm=%g_every=%g",
                             opt.states, opt.N, tostring(opt.ratio), opt.seed, h, core,
                             first and string.format("%.6f", first) or "auto", opt.angle,
                             opt.crossings, opt.trials, opt.target, opt.warm, opt.every)
local t0 = os.clock()
local r = flips.sample { sim = sim, h = h, core = core, first = first, every = opt.every, crossings = opt.crossings, trials = opt.trials,
                         target = opt.target, angle = opt.angle, seed = opt.seed, folder = folder,
                         progress = true }
local rows = {}
for i, s in ipairs(r.stages) do rows[i] = { i, s.from, s.lambda, s.trials, s.successes, s.p, s.collisions } end
columns.write(out, {
  title = "demon: forward flux sampling of the flips of the Maxwell demon (scenarios/paper/ffs.lua)\n" ..
          "wells eps <= -h, eps >= +h; tau = 1/(flux P) in collisions per particle; one row per interface",
  params = paper.params(sys, {
    { "h", h }, { "eps_star_measured", star or 0 }, { "angle", opt.angle }, { "crossings", opt.crossings },
    { "trials", opt.trials }, { "target", opt.target }, { "warm", opt.warm }, { "every", opt.every },
    { "core", r.core }, { "first", r.first }, { "tau", r.tau }, { "tau_err", r.tau_err }, { "tau_err_formula", r.err_formula },
    { "log_err", r.log_err }, { "tau_core", r.tau_core }, { "return_p", r.return_p },
    { "return_trials", r.return_trials }, { "flux", r.flux }, { "probability", r.probability },
    { "flux_time", r.flux_time }, { "flux_flips", r.flux_flips }, { "complete", r.complete and 1 or 0 },
    { "collisions", r.collisions }, { "per_particle", r.per_particle }, { "stages", #r.stages },
    { "cpu_seconds", os.clock() - t0 },
  }),
  names = { "stage", "from", "lambda", "trials", "successes", "p", "collisions" },
  rows = rows,
})
