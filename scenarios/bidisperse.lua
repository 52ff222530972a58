-- SPDX-License-Identifier: GPL-3.0-or-later
-- Competitive clustering of a bidisperse granular gas in two compartments
-- under gravity (Mikkelsen, van der Meer, van der Weele & Lohse, PRL 89,
-- 214301 (2002): "David vs. Goliath").
--
-- Two compartments joined by a small window near the floor, a saw-tooth
-- floor.  The large grains (diameter 2, mass 4: disks of one material, mass
-- as area) all start in the left compartment, the small ones (diameter 1,
-- mass 1) all in the right.  Below the clustering transition
-- the grains gather in one compartment; which one — the one that started
-- with the large grains or the one with the small — depends on the shaking.
--
-- The composition is the balance point of Eggers' picture: the scale
-- height of a compartment goes as 1/(sum of n_i sigma_i)^2, so with
-- N_small = 2 N_large neither side is the more dissipative at the start,
-- and what decides is what that leading order leaves out: how high each
-- species is thrown, and how the heavy grains pass their energy on.
--
--   demon scenarios/bidisperse.lua [quick|smoke] [equal] [large=N] [seed=N] [OUTDIR]   (default out/bidisperse)
--
-- `equal` gives both species mass 1 instead; large=N puts N large grains
-- among the 100 (default 33).  Writes bidisperse_runs.dat
-- (one line per run: where each species ended), bidisperse_summary.dat (per
-- v0: how often the cluster went to the large or to the small side),
-- bidisperse_series.dat (the first seed of each v0 in time), bidisperse.gp
-- and, with gnuplot, bidisperse.png.  Units: sigma_small = m_small = g = 1.
-- See docs/gravity.md.

local walls = require "demon.gravity_walls"
local flux = require "demon.gravity_flux"
local report = require "demon.gravity_report"
local columns = require "demon.columns"

local args = require "demon.args"
local opt = report.options(arg, "bidisperse", {
  about = "Competitive clustering of a bidisperse gas in two compartments (David vs. Goliath): where the cluster goes, by shaking strength.",
  modes = { full = "7 floor speeds, 6 seeds: about 5 min of one core", quick = "under a minute",
            smoke = "a few seconds (for the tests)" },
  words = { equal = "both species of mass 1 (rather than mass as area)" },
  keys = { { "large", 33, "the large grains among the 100", args.whole(0, 100) } },
})

local D = 2                                -- large diameter (small: 1)
local m_large = opt.equal and 1 or D * D   -- disks of one material: mass as area
local N_large = opt.large                  -- of 100 grains; 33: N_small ~ D N_large, Eggers' balance
local N_small = 100 - N_large
assert(N_large <= 100, "bidisperse: large=N needs N <= 100")
local alpha = 0.7
local width, height = 100, 200             -- two compartments 50 x 200
local window_at, window_width = 20, 4      -- large centres pass for 21 < y < 23
local tc = 1e-4
local v0s = opt.smoke and { 1.6 } or opt.quick and { 0.8, 1.6 } or { 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0 }
local seeds = opt.smoke and 1 or opt.quick and 2 or 6
local run_time = opt.smoke and 2000 or opt.quick and 10000 or 20000
local every, series_every = 5, 50
local clustered = 0.75                     -- a side holding this fraction of all grains has the cluster

report.folder(opt.outdir)
local params = {
  { "scenario", "bidisperse" }, { "d_small", 1 }, { "m_small", 1 }, { "d_large", D },
  { "m_large", m_large }, { "N_small", N_small }, { "N_large", N_large }, { "alpha", alpha },
  { "gravity", 1 }, { "width", width }, { "height", height }, { "window_at", window_at },
  { "window_width", window_width }, { "tc", tc }, { "run_time", run_time }, { "seeds", seeds },
  { "start", "large all left, small all right" }, { "clustered_above", clustered },
  { "seed", opt.seed }, { "mode", opt.smoke and "smoke" or opt.quick and "quick" or "full" },
  { "demon", demon.version },
}

local series = columns.open(opt.outdir .. "/bidisperse_series.dat", {
  title = "the first seed of each v0 in time: populations of the left (large at the start) and right\n"
    .. "compartments; one block per v0",
  params = params,
  names = { "v0", "time", "left_large", "left_small", "right_large", "right_small", "left_fraction" },
})

-- One run: the fractions of each species in the left compartment, averaged
-- over the second half of the run.
local function one_run(v0, seed, record)
  local sim <close> = demon.new{
    species = { { name = "small", diameter = 1, mass = 1, count = 0 },
                { name = "large", diameter = D, mass = m_large, count = 0 } },
    width = width, height = height, restitution = alpha, gravity = 1, temperature = v0 * v0,
    walls = { bottom = { sawtooth = v0 } },
    separators = walls.window{ x = 0.5, at = window_at, width = window_width, height = height },
    seed = seed, tc = tc,
  }
  sim:add{ species = "large", count = N_large, compartment = 1, temperature = v0 * v0 }
  sim:add{ species = "small", count = N_small, compartment = 2, temperature = v0 * v0 }
  local guard = flux.guard(sim, { temperature = v0 * v0 })
  local e0, tot0 = sim:energy() + sim:potential_energy(), sim:totals()
  local sl, ss, st, n, next_series = 0, 0, 0, 0, 0
  sim:run{ time = run_time, every = every, call = function(s)
    guard:check()
    local c = s:counts()
    if record and s:time() >= next_series - 1e-9 then
      series:row{ v0, s:time(), c[1].large, c[1].small, c[2].large, c[2].small,
                  c[1].total / (N_large + N_small) }
      next_series = next_series + series_every
    end
    if s:time() > 0.5 * run_time then
      sl, ss, st, n = sl + c[1].large / N_large, ss + c[1].small / N_small,
                      st + c[1].total / (N_large + N_small), n + 1
    end
  end }
  local tot = sim:totals()
  local residual = (sim:energy() + sim:potential_energy() - e0)
    - (tot.energy_in - tot0.energy_in - (tot.energy_lost - tot0.energy_lost) + guard.energy)
  return { large = sl / n, small = ss / n, total = st / n, kicks = guard.kicks, collisions = sim:collisions(),
           balance = residual / (e0 + tot.energy_in - tot0.energy_in) }
end

print(string.format("# Mikkelsen: %d large (d = %g, m = %g) left, %d small (d = 1, m = 1) right, alpha = %g, box %g x %g, window %g..%g, %s, seed %d, demon %s",
  N_large, D, m_large, N_small, alpha, width, height, window_at, window_at + window_width,
  opt.smoke and "smoke" or opt.quick and "quick" or "full", opt.seed, demon.version))
print("#    v0  seed   left: large  small  all   cluster       kicks  cpu_s")

local runs, summary, t_start, worst = {}, {}, os.clock(), 0
for iv, v0 in ipairs(v0s) do
  local goliath, david, none, sum, sum2 = 0, 0, 0, 0, 0
  for s = 1, seeds do
    local c0 = os.clock()
    local seed = opt.seed * 1000 + 10 * iv + s
    local r = one_run(v0, seed, s == 1)
    local side = r.total > clustered and 1 or (r.total < 1 - clustered and -1 or 0)
    if side == 1 then goliath = goliath + 1 elseif side == -1 then david = david + 1 else none = none + 1 end
    sum, sum2 = sum + r.total, sum2 + r.total ^ 2
    worst = math.max(worst, math.abs(r.balance))
    runs[#runs + 1] = { v0, seed, r.large, r.small, r.total, side, r.kicks, r.collisions, os.clock() - c0 }
    print(string.format("%7.2f %5d %12.3f %6.3f %6.3f   %-12s %6d %6.1f", v0, seed, r.large, r.small, r.total,
      side == 1 and "large side" or (side == -1 and "small side" or "none"), r.kicks, os.clock() - c0))
  end
  series:blank(); series:blank()
  local mean = sum / seeds
  summary[#summary + 1] = { v0, goliath / seeds, david / seeds, none / seeds, mean,
                            math.sqrt(math.max(0, sum2 / seeds - mean * mean)) }
end
series:close()

columns.write(opt.outdir .. "/bidisperse_runs.dat", {
  title = "one line per run: fractions of the large, the small and all grains in the left compartment (where\n"
    .. "the large started), mean over the second half; cluster: +1 on the large side, -1 on the small, 0 none",
  params = params,
  names = { "v0", "seed", "left_large", "left_small", "left_all", "cluster", "kicks", "collisions", "cpu_s" },
  rows = runs,
})
columns.write(opt.outdir .. "/bidisperse_summary.dat", {
  title = "per v0: the share of runs whose cluster went to the large side (Goliath), to the small side\n"
    .. "(David), or formed no cluster; mean and spread over the runs of the fraction left",
  params = params,
  names = { "v0", "large_side", "small_side", "no_cluster", "left_all_mean", "left_all_sd" },
  rows = summary,
})
print(string.format("# worst relative energy residual (with the guard's re-draws counted): %.2e", worst))

local script = table.concat({
  "# Competitive clustering: gnuplot bidisperse.gp (from this folder)",
  "set terminal pngcairo size 1200,520 font ',11'",
  "set output 'bidisperse.png'",
  "set multiplot layout 1,2",
  "set title 'Where the grains gather: fraction in the compartment that started with the large'",
  "set xlabel 'floor speed v_0'", "set ylabel 'fraction of the grains on the large side'",
  "set yrange [-0.05:1.05]", "set key outside bottom center horizontal",
  string.format("set arrow from graph 0, first %g to graph 1, first %g nohead dt 3 lc 'gray'", clustered, clustered),
  string.format("set arrow from graph 0, first %g to graph 1, first %g nohead dt 3 lc 'gray'", 1 - clustered, 1 - clustered),
  "set label 'cluster with the large (Goliath)' at graph 0.03, first 0.9",
  "set label 'cluster with the small (David)' at graph 0.03, first 0.1",
  "plot 'bidisperse_runs.dat' u 1:5 w p pt 7 lc 'black' t 'all grains, each run', \\",
  "  '' u ($1 + 0.015):3 w p pt 6 lc 'red' t 'large grains', '' u ($1 - 0.015):4 w p pt 4 lc 'blue' t 'small grains', \\",
  "  'bidisperse_summary.dat' u 1:2 w lp lw 2 pt 5 lc 'dark-green' t 'share of runs: cluster on the large side'",
  "unset arrow", "unset label",
  "set title 'Fraction on the large side in time (first seed of each v_0)'",
  "set xlabel 'time / 1000'", "set key outside right",
  string.format("plot for [i=0:%d] 'bidisperse_series.dat' index i u ($2/1000):7 w l lw 1.5 t sprintf('v_0 = %%s', word('%s', i+1))",
    #v0s - 1, table.concat((function() local t = {} for i, v in ipairs(v0s) do t[i] = tostring(v) end return t end)(), " ")),
  "unset multiplot",
}, "\n") .. "\n"
local drawn = report.figure(opt.outdir, "bidisperse.gp", script)
print(string.format("# %s: bidisperse_runs.dat bidisperse_summary.dat bidisperse_series.dat bidisperse.gp%s; %.1f s",
  opt.outdir, drawn and " bidisperse.png" or "", os.clock() - t_start))
