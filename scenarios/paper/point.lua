-- SPDX-License-Identifier: GPL-3.0-or-later
-- point.lua — one run of the Maxwell demon: the unit of work of every sweep
-- behind Figs. 2, 3b and 4 and of the flux function.
--
--   demon scenarios/paper/point.lua N=1000 ratio=3 seed=1 [cpp=20000] [warm=1000]
--         [every=1] [alpha=0.9] [y0=0.4] [packing=0.015] [aspect=1]
--         [heavy_fraction=0.5] [out=FILE]
--   demon sweep scenarios/paper/point.lua --grid N=200:2000:200 --grid ratio=2,3,5 --seeds 8
--
-- Runs `warm` collisions per particle to leave the symmetric start, then
-- `cpp` more, sampling the populations of the left compartment every
-- `every` collisions per particle, with the engine's exact flux tallies on.
-- Writes (to `out`, default out/point/N=..._ratio=..._seed=....dat) one row
-- per population n = 0..N of the left compartment:
--   n, eps = (N - 2n)/(2N),
--   time            time the left compartment held exactly n grains (exact),
--   samples         samples with N_left = n,
--   samples_heavy   samples with N_heavy_left = n (n <= N_heavy),
--   samples_light   samples with N_light_left = n,
--   out_left, out_left_heavy, out_left_light     grains that left the left
--                   compartment while it held n (all, heavy, light),
--   out_right, out_right_heavy, out_right_light  grains that left the right
--                   compartment while the left held n.
-- Rates through the opening as functions of N_left: left -> right is
-- out_left/time, right -> left is out_right/time.  The header holds every
-- parameter and the run's summary (<eps>, <|eps|>, per species, its speed),
-- and `side_files = joint series`: two side files beside it, `out` with
-- .dat replaced by .joint and .series (so `demon.sweep` reads only the main
-- file, and stores them beside its result as NAME.joint, NAME.series),
-- written first (a main file never stands without its side files).
-- The .series holds the left compartment's populations at every sample:
--   cpp (collisions per particle since the warm-up), n1 (heavy), n2 (light).
-- The .joint holds the joint tallies: one
-- row per state (n1 heavy, n2 light) of the left compartment (the right
-- holds N_heavy - n1, N_light - n2) that was held or departed from:
--   n1, n2, time    the exact time the left compartment held (n1, n2),
--   out_left_1, out_left_2    heavy and light grains that left the left
--                   compartment while it held (n1, n2),
--   out_right_1, out_right_2  heavy and light grains that left the right
--                   compartment then.
-- paper.point_joint(out) and paper.point_series(out) read them back.
-- Cost: N/2 x (warm + cpp) collisions at about 8e5 per second: N = 1000 at
-- the defaults takes about 13 s (its declaration below: --help).

local paper = require "demon.paper"
local columns = require "demon.columns"
local analysis = require "demon.analysis"

-- The command line, declared once (demon.args): checked before the run,
-- a mistake refused in one line with exit status 2 (a bad command line:
-- `demon sweep` checks task 1's this way before it makes anything; cp=100
-- for cpp would otherwise run the default's 20000 collisions per
-- particle), listed by --help, and the cost `demon sweep` estimates a
-- sweep's by.  The values of demon.params count as arguments too.
local args = require "demon.args"
local words = { [0] = arg[0] }
for i = 1, #arg do words[i] = arg[i] end
local in_arg = {}
for _, a in ipairs(words) do in_arg[a:match("^([%w_]+)=") or ""] = true end
local extra = {}
for k in pairs(demon.params or {}) do if not in_arg[k] then extra[#extra + 1] = k end end
table.sort(extra)
for _, k in ipairs(extra) do words[#words + 1] = k .. "=" .. tostring(demon.params[k]) end

-- What a run costs: N/2 (warm + cpp) collisions at about 8e5 a second of
-- one core (6e5 to 1e6 measured on the development machine, under load);
-- memory about 6 MB, 72 bytes a state (n1, n2) of the joint flux tallies
-- and 150 a sample of the series (N = 1000 at the defaults: 11 s, 26 MB
-- measured; N = 4000: 288 MB).
local RATE = 8e5
local function estimate(o)
  local n1 = math.floor(o.N * (o.heavy_fraction or 0.5) + 0.5)
  local seconds = o.N / 2 * (o.warm + o.cpp) / RATE
  local bytes = 6e6 + 72 * (n1 + 1) * (o.N - n1 + 1) + 150 * o.cpp / o.every
  return seconds, bytes
end

local opt = args.parse(words, {
  about = "One run of the Maxwell demon (the paper's system): the unit of work of the sweeps behind Figs. 2, 3b, 4 and flux.lua.",
  keys = {
    { "N", 1000, "the number of grains", args.whole(2) },
    { "ratio", 3, "the mass ratio m1/m2", args.positive },
    { "seed", 1, "the seed", args.whole(0) },
    { "cpp", 20000, "collisions per particle measured", args.positive },
    { "warm", 1000, "collisions per particle before the measurement", args.nonnegative },
    { "every", 1, "collisions per particle between two samples", args.positive },
    { "alpha", 0.9, "the restitution of every pair", args.fraction },
    { "y0", 0.4, "the height of the opening, a fraction of the box's", args.fraction },
    { "packing", 0.015, "the mean packing fraction", args.positive },
    { "aspect", 1, "the box's height over its width", args.positive },
    { "heavy_fraction", 0.5, "the heavy grains' share", args.fraction },
    { "out", "out/point/N=..._ratio=..._seed=....dat", "the result file", args.text },
  },
  cost = "N/2 (warm + cpp) collisions at about 8e5 a second of one core; memory about 6 MB " ..
         "+ 72 bytes x (N/2)^2 (the joint tallies) + 150 bytes a sample",
  estimate = estimate,
})
local N, ratio, seed, cpp, warm, every = opt.N, opt.ratio, opt.seed, opt.cpp, opt.warm, opt.every
local P = { alpha = opt.alpha, y0 = opt.y0, packing = opt.packing, aspect = opt.aspect,
            heavy_fraction = opt.heavy_fraction, out = opt.given.out and opt.out or nil }
local sys = { N = N, ratio = ratio, seed = seed, alpha = P.alpha, y0 = P.y0, packing = P.packing,
              aspect = P.aspect, heavy_fraction = P.heavy_fraction, flux = true }
local out = P.out or string.format("out/point/N=%d_ratio=%s_seed=%d.dat", N, tostring(ratio), seed)
if not P.out then paper.mkdir("out/point") end

local sim = paper.system(sys)
local n1, n2 = paper.split(N, P.heavy_fraction)
local t0 = os.clock()
sim:run { per_particle = warm }
sim:flux_reset()

local samples, sh, sl = {}, {}, {}
for n = 1, N + 1 do samples[n], sh[n], sl[n] = 0, 0, 0 end
local series = { cpp = {}, n1 = {}, n2 = {} }
local cpp0 = sim:per_particle()
local stats = sim:run { per_particle = cpp, every = every, call = function(s)
  local c = s:counts()[1]
  samples[c.total + 1] = samples[c.total + 1] + 1
  sh[c.heavy + 1] = sh[c.heavy + 1] + 1
  sl[c.light + 1] = sl[c.light + 1] + 1
  local k = #series.cpp + 1
  series.cpp[k], series.n1[k], series.n2[k] = s:per_particle() - cpp0, c.heavy, c.light
end }
local seconds = os.clock() - t0

local fl = sim:flux { compartment = 1 }
local flh = sim:flux { compartment = 1, species = "heavy" }
local fll = sim:flux { compartment = 1, species = "light" }
local fr = sim:flux { compartment = 2 }
local frh = sim:flux { compartment = 2, species = "heavy" }
local frl = sim:flux { compartment = 2, species = "light" }

local function summary(w, M)
  local _, mean, mean_abs = analysis.moments(analysis.lattice(w, M))
  return mean, mean_abs
end
local m, ma = summary(samples, N)
local mh, mah = summary(sh, n1)
local ml, mal = summary(sl, n2)

-- The joint tallies of the left compartment's state: each row's right
-- compartment counts are those of the complementary state.
local function joint_rows()
  local left, right = sim:flux_joint { compartment = 1 }, sim:flux_joint { compartment = 2 }
  local heavy = left.species[1] == "heavy" and 1 or 2        -- the paper's species 1
  local light = 3 - heavy
  local N1, N2 = left["N" .. heavy], left["N" .. light]
  local rows, order = {}, {}
  local function row(t, i, complement)
    local a, b = t["n" .. heavy][i], t["n" .. light][i]
    if complement then a, b = N1 - a, N2 - b end
    local key = a * (N2 + 1) + b
    if not rows[key] then
      rows[key] = { a, b, 0, 0, 0, 0, 0 }
      order[#order + 1] = key
    end
    return rows[key]
  end
  for i = 1, #left.time do
    local r = row(left, i, false)
    r[3], r[4], r[5] = left.time[i], left["out" .. heavy][i], left["out" .. light][i]
  end
  for i = 1, #right.time do
    local r = row(right, i, true)
    r[6], r[7] = right["out" .. heavy][i], right["out" .. light][i]
  end
  table.sort(order)
  local list = {}
  for _, key in ipairs(order) do list[#list + 1] = rows[key] end
  return list
end

local joint = out:gsub("%.dat$", "") .. ".joint"
columns.write(joint, {
  title = "demon: one run of the Maxwell demon (scenarios/paper/point.lua)\n" ..
          "joint tallies of the left compartment's state (n1 heavy, n2 light), exact",
  params = paper.params(sys, { { "warm", warm }, { "cpp", cpp }, { "main", out:match("([^/]*)$") } }),
  names = { "n1", "n2", "time", "out_left_1", "out_left_2", "out_right_1", "out_right_2" },
  rows = joint_rows(),
})

-- The series of the left compartment's populations, for the flips
-- (scenarios/paper/theory.lua): a second side file, .series.
local series_path = out:gsub("%.dat$", "") .. ".series"
columns.write(series_path, {
  title = "demon: one run of the Maxwell demon (scenarios/paper/point.lua)\n" ..
          "populations of the left compartment at every sample (cpp: collisions per particle since the warm-up)",
  params = paper.params(sys, { { "warm", warm }, { "cpp", cpp }, { "every", every }, { "main", out:match("([^/]*)$") } }),
  names = { "cpp", "n1", "n2" },
  columns = { series.cpp, series.n1, series.n2 },
})

local w <close> = columns.open(out, {
  title = "demon: one run of the Maxwell demon (scenarios/paper/point.lua)\n" ..
          "populations of the left compartment, exact flux tallies",
  params = paper.params(sys, {
    { "warm", warm }, { "cpp", cpp }, { "every", every },
    { "collisions", stats.collisions }, { "sim_time", stats.time }, { "cpu_seconds", seconds },
    { "mean_eps", m }, { "mean_abs_eps", ma }, { "mean_eps_heavy", mh },
    { "mean_abs_eps_heavy", mah }, { "mean_eps_light", ml }, { "mean_abs_eps_light", mal },
    { "side_files", "joint series" },
  }),
  names = { "n", "eps", "time", "samples", "samples_heavy", "samples_light",
            "out_left", "out_left_heavy", "out_left_light",
            "out_right", "out_right_heavy", "out_right_light" },
})
for n = 0, N do
  -- the right compartment holds N - n while the left holds n
  local r = N - n + 1
  w:row { n, analysis.asymmetry_of(N, n), fl.time[n + 1], samples[n + 1], sh[n + 1], sl[n + 1],
          fl.out[n + 1], flh.out[n + 1], fll.out[n + 1], fr.out[r], frh.out[r], frl.out[r] }
end
