-- SPDX-License-Identifier: GPL-3.0-or-later
-- flips.lua — beyond the paper: the mean time between flips where brute
-- force never sees one.  Forward flux sampling (demon.flips, run by
-- scenarios/paper/ffs.lua) is checked against brute-force residence times
-- (point.lua's runs, the flips counted by demon.analysis.flips as fig3.lua
-- counts them) at the N where flips are seen, for two sizes of the
-- perturbation that makes branches part, and then carried to the N where
-- no run flips.  m1/m2 = 3, alpha = 0.9: the paper's set-up (demon.paper).
--
--   demon scenarios/paper/flips.lua [quick|smoke] [OUTDIR] [jobs=K] [h=H] [run=0] [key=value ...]
--
--   full : brute force at N = 750, 800 (8 seeds x 6e4 collisions per particle:
--          about 8 min of one core); FFS at N = 750, 800 with angles 1e-9 and
--          1e-4, 4 seeds each (about 10 min), at N = 900 and 1000 with 1e-9,
--          one seed each, and at N = 1200 with 3/4 of the crossings, half the
--          trials and interfaces placed for 0.1 (some 20-40 interfaces
--          there: 10-30 min of one core each).
--   quick: N = 750 with narrower wells (h = 0.03: flips every ~10^3
--          collisions per particle), brute force 2 x 2e4, FFS 2 seeds x 2
--          angles: about 1-2 min of one core (the test, tests/cli/flips.sh).
--   smoke: N = 200, seconds.
-- The wells are eps < -h and eps > +h with h = eps*/2 (fig3.lua's flips)
-- at the N of the brute force, eps* of the pooled pdf of its runs
-- (demon.paper.point_summary); beyond them, where eps*/2 is far outside the
-- wells, h = m - s, one spread inside the mean |eps| of a well (below);
-- h= given fixes it for every N.
-- Every run is a task of `demon sweep` (brute force OUTDIR/brute, FFS
-- OUTDIR/ffs/N=..., OUTDIR/ffs/beyond, OUTDIR/ffs/beyond_fast), so a
-- figure killed half-way resumes where it stopped (an FFS task from its
-- last stage, OUTDIR/states); run=0 runs nothing and draws what is there.
-- Writes flips.dat (FFS: tau against N, per angle, with errors and cost),
-- flips_brute.dat (brute force), flips_stages.dat (the crossing
-- probability of every interface of every run), flips.gp, flips.png.

local paper = require "demon.paper"
local analysis = require "demon.analysis"
local columns = require "demon.columns"
local sweep = require "demon.sweep"
local args = require "demon.args"
local t0 = paper.clock()
local opt = paper.options(arg, {
  about = "Beyond the paper: the mean time between flips by forward flux sampling, checked against brute force, " ..
          "carried to the N where no run flips.",
  modes = { full = "about 40-50 min of one core", quick = "about 1-2 min of one core", smoke = "seconds" },
  keys = {
    { "ratio", 3, "the mass ratio m1/m2", args.positive },
    { "h", { full = 0, quick = 0.03, smoke = 0.05 }, "the wells eps <= -h, eps >= h (0: eps*/2 at each N)",
      args.nonnegative },
    { "brute_seeds", { full = 8, quick = 2, smoke = 1 }, "brute-force runs an N", args.whole(1) },
    { "brute_cpp", { full = 60000, quick = 20000, smoke = 400 }, "collisions per particle of a brute-force run",
      args.positive },
    { "ffs_seeds", { full = 4, quick = 2, smoke = 1 }, "FFS runs an N and angle where brute force runs",
      args.whole(1) },
    { "crossings", { full = 40, quick = 30, smoke = 6 }, "first-interface crossings of an FFS run", args.whole(2) },
    { "trials", { full = 80, quick = 60, smoke = 8 }, "trials per interface of an FFS run", args.whole(2) },
    { "jobs", "every core", "runs at a time", args.whole(1) },
    { "run", 1, "0: run nothing, draw from the runs there are", args.whole(0) },
  },
})
local sets = {
  full  = { brute = { 750, 800 }, beyond = { 900, 1000 }, far = { 1200 }, angles = { 1e-9, 1e-4 } },
  quick = { brute = { 750 }, beyond = {}, far = {}, angles = { 1e-9, 1e-4 } },
  smoke = { brute = { 200 }, beyond = { 240 }, far = { 260 }, angles = { 1e-9, 1e-4 } },
}
local S = sets[opt.mode]
local ratio, warm = opt.ratio, opt.mode == "smoke" and 50 or 1000
local jobs = opt.given.jobs and opt.jobs or nil
local function ffs_script() return paper.here(arg) .. "/ffs.lua" end

-- ** Brute force: point.lua's runs, the flips in their series ***************************

local brute_dir = opt.out .. "/brute"
local function run_sweep(cfg)
  if opt.run == 0 then return 0 end
  return sweep.run(cfg)
end
local failed = run_sweep { script = paper.point_script(arg), grid = { { "N", S.brute }, { "ratio", { ratio } } },
                           seeds = (function() local l = {} for s = 1, opt.brute_seeds do l[s] = s end return l end)(),
                           set = { { "cpp", string.format("%g", opt.brute_cpp) }, { "warm", string.format("%g", warm) } },
                           out = brute_dir, jobs = jobs }
if failed > 0 then error("flips.lua: " .. failed .. " brute-force runs failed; see " .. brute_dir .. "/logs", 0) end

local byN = {}
for _, r in ipairs(sweep.results(brute_dir)) do
  local v = r.values
  if v.ratio == ratio and v.seed <= opt.brute_seeds then
    local g = byN[v.N] or { N = v.N, ratio = ratio, runs = {}, series = {} }
    byN[v.N] = g
    g.runs[#g.runs + 1] = columns.read(r.path)
    g.series[#g.series + 1] = paper.point_series(r.path)
  end
end

local h_of, brute = {}, {}
for _, N in ipairs(S.brute) do
  local g = byN[N]
  local star = paper.point_summary(g).total.star
  local h = opt.h > 0 and opt.h or star / 2
  if h <= 0 then error(string.format("flips.lua: N = %d has eps* = 0 in its runs: no wells to flip between (give h=)", N), 0) end
  h_of[N] = h
  local list, collisions = {}, 0
  for i, sr in ipairs(g.series) do
    local eps = {}
    for q = 1, #sr.columns.cpp do eps[q] = analysis.asymmetry_of(N, sr.columns.n1[q] + sr.columns.n2[q]) end
    list[i] = analysis.flips(sr.columns.cpp, eps, { h = h })
    collisions = collisions + g.runs[i].params.collisions
  end
  local pooled = analysis.pool_flips(list)
  brute[N] = { N = N, star = star, h = h, runs = #list, flips = pooled.nflips, time = pooled.time, tau = pooled.mean,
               err = pooled.nflips > 0 and pooled.mean / math.sqrt(pooled.nflips) or 0, collisions = collisions }
end

-- ** FFS: at the N of the brute force, one sweep an N (its h fixed) over
-- the angles and seeds; beyond them, one sweep over N, each run measuring
-- its wells (ffs.lua h=0 wells=well: a run of 3000 collisions per particle
-- in one well, m and s the mean and spread of |eps| there).  eps*/2 is no
-- edge of a well there: from N = 1000 on it lies 4 to 6 s above the bottom,
-- the system hardly ever goes as far, and FFS would need a rare event to
-- start from.  There the wells are |eps| > h = m - s (one spread from
-- their mean: the system leaves them every few hundred collisions per
-- particle), the first interface at -h + s/2 (at N = 1200: -h + s/10, the
-- flux through -h + s/2 being one crossing in 10^4 collisions per particle).  A flip of these wells
-- is one of eps*/2 (it passes +-eps*/2 on its way); the other way round
-- they differ by the flips of eps*/2 that turn back before m - s of the new
-- well, which a well this deep does not make (docs/paper.md, "Flips beyond
-- brute force").

local seeds = {}
for s = 1, opt.ffs_seeds do seeds[s] = s end
local ffs = {}                           -- N -> angle -> list of results
local common = { { "ratio", string.format("%g", ratio) }, { "crossings", string.format("%d", opt.crossings) },
                 { "trials", string.format("%d", opt.trials) }, { "warm", string.format("%g", warm) },
                 { "states", opt.out .. "/states" } }
local function with(extra)
  local l = {}
  for _, kv in ipairs(extra) do l[#l + 1] = kv end
  for _, kv in ipairs(common) do l[#l + 1] = kv end
  return l
end
local function collect(dir)
  for _, r in ipairs(sweep.results(dir)) do
    local t = columns.read(r.path)
    local N, a = t.params.N, t.params.angle
    ffs[N] = ffs[N] or {}
    ffs[N][a] = ffs[N][a] or {}
    table.insert(ffs[N][a], t)
    h_of[N] = t.params.h
  end
end
for _, N in ipairs(S.brute) do
  local dir = string.format("%s/ffs/N=%d", opt.out, N)
  local fail = run_sweep { script = ffs_script(), grid = { { "angle", S.angles } }, seeds = seeds,
    set = with { { "N", string.format("%d", N) }, { "h", string.format("%.6f", h_of[N]) } }, out = dir, jobs = jobs }
  if fail > 0 then error("flips.lua: " .. fail .. " FFS runs failed; see " .. dir .. "/logs", 0) end
  collect(dir)
end
-- beyond: as the N of the brute force; far (the deepest wells, where a
-- passage takes some 30 interfaces at target 0.2): half the crossings and
-- trials, and interfaces placed for 0.1, so that one run takes minutes
local function beyond(Ns, dir, extra)
  if #Ns == 0 then return end
  local set = { { "h", opt.h > 0 and string.format("%.6f", opt.h) or "0" }, { "wells", "well" },
                { "angle", string.format("%g", S.angles[1]) } }
  local by = {}
  for _, e in ipairs(extra) do by[e[1]] = e end
  for _, kv in ipairs(common) do               -- in common's order, extra's values; extra's own keys after trials
    set[#set + 1] = by[kv[1]] or kv
    by[kv[1]] = nil
    if kv[1] == "trials" then
      for _, e in ipairs(extra) do if by[e[1]] then set[#set + 1] = e; by[e[1]] = nil end end
    end
  end
  local fail = run_sweep { script = ffs_script(), grid = { { "N", Ns } }, seeds = { 1 }, set = set, out = dir, jobs = jobs }
  if fail > 0 then error("flips.lua: " .. fail .. " FFS runs failed; see " .. dir .. "/logs", 0) end
  collect(dir)
end
beyond(S.beyond, opt.out .. "/ffs/beyond", {})
beyond(S.far, opt.out .. "/ffs/beyond_fast", {
  { "crossings", string.format("%d", math.max(2, opt.crossings * 3 // 4)) },
  { "trials", string.format("%d", math.max(2, opt.trials // 2)) }, { "target", "0.1" }, { "first_s", "0.1" } })
local Ns = {}
for N in pairs(ffs) do Ns[#Ns + 1] = N end
table.sort(Ns)

-- ** The tables *****************************************************************************

-- Independent runs of one (N, angle) pooled by their rates k = 1/tau:
-- each run's estimate of k = flux x P is a product of unbiased factors, so
-- the mean of the k is the estimate (the mean of the tau would carry the
-- bias of 1/x, about + (relative error)^2: +10% for runs of 30%);
-- tau = 1/mean(k), its error from the runs' bootstrap errors
-- (err_k = err_tau / tau^2, added in quadrature), the same with the
-- propagated errors; the cost summed.
-- A run that did not reach the other well (or whose bootstrap had too
-- few replicates for an error) is left out, and said so; nil when none is left.
local function pool_ffs(list, what)
  local n, k, e2, f2, l2, cost, stages = 0, 0, 0, 0, 0, 0, 0
  for _, t in ipairs(list) do
    local p = t.params
    local tau, err, ef = tonumber(p.tau), tonumber(p.tau_err), tonumber(p.tau_err_formula)
    if p.complete == 1 and tau and err and ef and tau < math.huge and err == err then
      n, k = n + 1, k + 1 / tau
      e2, f2 = e2 + (err / tau ^ 2) ^ 2, f2 + (ef / tau ^ 2) ^ 2
      l2 = l2 + ((tonumber(p.log_err) or 0) / tau) ^ 2      -- (k_s x its relative error)^2
      cost, stages = cost + p.collisions, stages + p.stages
    else
      print(string.format("# %s, seed %s: left out (%s)", what, tostring(p.seed),
                          p.complete == 1 and "no bootstrap error" or "did not reach the other well"))
    end
  end
  if n == 0 then return nil end
  k = k / n
  local tau = 1 / k
  return { runs = n, tau = tau, err = tau * tau * math.sqrt(e2) / n, err_formula = tau * tau * math.sqrt(f2) / n,
           log_err = math.sqrt(l2) / (k * n),
           collisions = cost, stages = stages / n }
end

local rows, stage_rows, table_lines = {}, {}, {}
for _, N in ipairs(Ns) do
  local angles = {}
  for a in pairs(ffs[N]) do angles[#angles + 1] = a end
  table.sort(angles)
  for _, a in ipairs(angles) do
    local f = pool_ffs(ffs[N][a], string.format("N = %d, angle %g", N, a))
    local b = brute[N]
    if f then
      local rel = f.err / f.tau
      local equivalent = require("demon.flips").brute_cost(f.tau, rel, N)
      local z = b and b.flips > 0 and (f.tau - b.tau) / math.sqrt(f.err ^ 2 + b.err ^ 2) or 0
      rows[#rows + 1] = { N, h_of[N], a, f.runs, f.tau, f.err, f.err_formula, f.stages, f.collisions, equivalent,
                          equivalent / f.collisions, b and 1 or 0, z, f.log_err, f.tau * math.exp(-f.log_err),
                          f.tau * math.exp(f.log_err) }
      table_lines[#table_lines + 1] = { N = N, h = h_of[N], angle = a, f = f, b = b, z = z,
                                        ratio = equivalent / f.collisions }
    end
    for s, t in ipairs(ffs[N][a]) do
      local P = 1
      local from = t.columns.from[1]
      stage_rows[#stage_rows + 1] = { N, a, t.params.seed, 0, from, from, from / h_of[N], 0, 0, 1, 1 }
      for i = 1, #t.columns.stage do
        P = P * t.columns.p[i]
        stage_rows[#stage_rows + 1] = { N, a, t.params.seed, t.columns.stage[i], t.columns.from[i], t.columns.lambda[i],
                                        t.columns.lambda[i] / h_of[N], t.columns.trials[i], t.columns.successes[i],
                                        t.columns.p[i], P }
      end
      if s < #ffs[N][a] or a ~= angles[#angles] or N ~= Ns[#Ns] then stage_rows[#stage_rows + 1] = false end
    end
  end
end

paper.write(opt.out .. "/flips.dat", {
  title = "Mean residence in an asymmetric state by forward flux sampling (collisions per particle), m1/m2 = " .. ratio ..
          "\nwells eps < -h, eps > h (h = eps*/2 where brute force ran, else m - s of the well); tau = 1/(mean of the runs' " ..
          "1/tau), err from their bootstrap errors,\nerr_formula the same with the standard FFS propagation; ffs_collisions = their cost (all runs); " ..
          "brute_equivalent = collisions a brute-force\nrun needs for the same relative error ((tau/err)^2 flips of tau " ..
          "each, N/2 collisions a collision per particle); z = (tau - brute)/combined error where brute force ran;\n" ..
          "log_err = the bootstrap error of ln tau, tau_low, tau_high = tau exp(-+log_err) (the figure's bars)",
  params = paper.common_params { { "mass_ratio", ratio }, { "crossings", opt.crossings }, { "trials", opt.trials },
                                 { "warm", warm } },
  names = { "N", "h", "angle", "runs", "tau", "err", "err_formula", "stages", "ffs_collisions", "brute_equivalent",
            "cost_ratio", "brute", "z", "log_err", "tau_low", "tau_high" },
  rows = rows })
local brows = {}
for _, N in ipairs(S.brute) do
  local b = brute[N]
  brows[#brows + 1] = { N, b.star, b.h, b.runs, b.flips, b.time, b.tau, b.err, b.collisions }
end
paper.write(opt.out .. "/flips_brute.dat", {
  title = "Brute force: flips in point.lua's series (demon.analysis.flips, hysteresis +-h, h = eps*/2 of the pooled " ..
          "pdf), m1/m2 = " .. ratio .. "\ntau = total length / flips (collisions per particle), err = tau/sqrt(flips)",
  params = paper.common_params { { "mass_ratio", ratio }, { "cpp", opt.brute_cpp }, { "warm", warm } },
  names = { "N", "eps_star", "h", "runs", "flips", "length", "tau", "err", "collisions" },
  rows = brows })
local sw <close> = columns.open(opt.out .. "/flips_stages.dat", {
  title = "The interfaces of every FFS run (one block per run): p = P(reach lambda before falling back to eps <= -h | " ..
          "start at from),\nP = the product up to this interface (the last is the crossing probability from lambda_0 = -h/2);" ..
          " stage 0: lambda_0 itself, P = 1",
  params = paper.common_params { { "mass_ratio", ratio } },
  names = { "N", "angle", "seed", "stage", "from", "lambda", "lambda_over_h", "trials", "successes", "p", "P" } })
for _, r in ipairs(stage_rows) do
  if r then sw:row(r) else sw:blank(); sw:blank() end
end
sw:close()

print(string.format("# flips (%s): m1/m2 = %g; tau in collisions per particle", opt.mode, ratio))
print("#    N      h     angle  runs   FFS tau +- err (formula)        brute force tau +- err (flips)     z   cost ratio")
for _, l in ipairs(table_lines) do
  local bf = l.b and string.format("%10.4g +- %-9.3g (%d)", l.b.tau, l.b.err, l.b.flips) or string.format("%27s", "-")
  print(string.format("%6d %6.4f %8.0e %4d  %10.4g +- %-9.3g (%-9.3g) %s %6.2f %8.3g", l.N, l.h, l.angle, l.f.runs,
                      l.f.tau, l.f.err, l.f.err_formula, bf, l.z, l.ratio))
end

-- ** The figure ***************************************************************************

local colour = paper.N_colours(Ns)
local pa, pb = {}, {}
local shift = { [S.angles[1]] = -6, [S.angles[2]] = 6 }
for k, a in ipairs(S.angles) do
  local sel = {}
  for _, r in ipairs(rows) do if r[3] == a then sel[#sel + 1] = r end end
  if #sel > 0 then
    pa[#pa + 1] = string.format("'flips.dat' u ($3 == %g ? $1 %+d : 1/0):5:15:16 w yerrorbars pt %d ps 1.2 lc rgb '%s' " ..
                                "t 'FFS, angle %g'", a, shift[a], k == 1 and 7 or 6, k == 1 and "#1f4e9a" or "#c0392b", a)
  end
end
pa[#pa + 1] = "'flips_brute.dat' u 1:7:8 w yerrorbars pt 5 ps 1.2 lc rgb 'black' t 'brute force'"
local block = 0
for _, N in ipairs(Ns) do
  local first = true
  for _, a in ipairs(S.angles) do
    for _ in ipairs(ffs[N][a] or {}) do
      if a == S.angles[1] then
        pb[#pb + 1] = string.format("'flips_stages.dat' index %d u 7:11 w lp pt 7 ps 0.6 lc rgb '%s' %s", block,
                                    colour(N), first and string.format("t 'N = %d'", N) or "notitle")
        first = false
      end
      block = block + 1
    end
  end
end
local fig = paper.figure(opt)
fig:draw("flips.gp", fig:head("flips.png", 1200, 500) .. string.format([[
set multiplot layout 1,2 title "%s"
set title "(a) %s"
set xlabel "N"; set ylabel "τ (collisions per particle)"; set logscale y; set format y "10^{%%L}"
set key top left font ",9"; set offsets 30, 30, 0, 0
plot %s
set title "(b) %s"
unset offsets; set xlabel "λ / h (λ = −wε: toward the other well)"; set ylabel "P(reach λ | start at λ_0)"
set key bottom left font ",8"; set yrange [*:1.5]
plot %s
unset multiplot
]], fig:title(string.format("Flips beyond brute force (demon, %s): m_1/m_2 = %g, α = 0.9", opt.mode, ratio),
              string.format("flips: m_1/m_2 = %g", ratio)),
    fig:title("mean residence in a well: forward flux sampling and brute force", "mean residence"),
    table.concat(pa, ", \\\n     "),
    fig:title("probability of reaching each interface before falling back", "crossing probabilities"),
    table.concat(pb, ", \\\n     ")))
paper.finish(opt, t0, { "flips.dat", "flips_brute.dat", "flips_stages.dat", fig:name("flips.gp"), fig:name("flips.png") })
