-- SPDX-License-Identifier: GPL-3.0-or-later
-- fig3.lua — Fig. 3 of Barrat & Trizac (2003), m1/m2 = 3:
-- (a) the number of light grains in the left compartment against time (in
--     collisions per particle) for several N, from the symmetric start;
-- (b) the probability distribution of eps, pooled over the run and over
--     seeds, for several N (with the kernel estimate behind eps*);
-- and, beyond the figure, (c) the flips between the two asymmetric states
-- found in the series of (a) (hysteresis at +-h, h = eps*/2) and the
-- distribution of the residence times between them.
--
--   demon scenarios/paper/fig3.lua [quick|smoke] [OUTDIR] [runs=DIR] [jobs=K] [seeds=S]
--
--   full : (a) N = 400, 600, 700, 800, 900, 1000, 3e4 collisions per particle each,
--          and (c) with 4 seeds at N = 750 and 800 (about 6 min of one core);
--          (b) point.lua runs N = 200..1600 step 200 and 700, 750, 900,
--          4 seeds, 2e4 coll./particle (the runs of fig2: 0 s if they exist,
--          else about 17 min of one core).
--   quick: (a) N = 400, 800, 1000, 3000 coll./particle, (c) 2 seeds at 800; (b) N = 200..1200, 1 seed,
--          2000 coll./particle: about 25 s of one core.
--   smoke: a few seconds.
-- Writes fig3a_N=*.dat (the series), fig3b.dat (pdfs), fig3c.dat (survival of
-- the residence times, when a run has a complete one), fig3_flips.dat (a
-- table per N), fig3.gp, fig3.png.

local paper = require "demon.paper"
local measure = require "demon.measure"
local analysis = require "demon.analysis"
local columns = require "demon.columns"
local t0 = paper.clock()
local args = require "demon.args"
local opt = paper.runs_options(arg, {
  about = "Fig. 3 of Barrat & Trizac (2003): the light grains on the left against time, the pdf of eps, and the flips between the asymmetric states.",
  modes = { full = "(a, c) about 6 min of one core; (b) the runs of fig2: 0 s if they exist, else about 17 min",
            quick = "about 25 s of one core", smoke = "a few seconds" },
  keys = { { "ratio", 3, "the mass ratio m1/m2", args.positive },
           { "length", { full = 30000, quick = 3000, smoke = 100 }, "collisions per particle of each series (a)", args.positive } },
})
local ratio = opt.ratio
local sets = {
  full  = { series = { 400, 600, 700, 800, 900, 1000 }, length = 30000, every = 2,
            flips = { 750, 800 }, flip_seeds = 4,
            Ns = { 200, 400, 600, 700, 750, 800, 900, 1000, 1200, 1400, 1600 } },
  quick = { series = { 400, 800, 1000 }, length = 3000, every = 2, flips = { 800 }, flip_seeds = 2, Ns = { 200, 400, 600, 800, 1000, 1200 } },
  smoke = { series = { 40, 80 }, length = 100, every = 1, flips = { 80 }, flip_seeds = 2, Ns = { 40, 80 } },
}
local S = sets[opt.mode]
local length = opt.length

-- (b) first: the pooled pdfs give eps* for the flip thresholds of (a)
paper.sweep_points(opt, opt.runs, S.Ns, { ratio }, opt.seeds, arg)
paper.sweep_flip_points(opt, opt.runs, { ratio }, arg)
local groups = paper.point_runs(opt.runs, function(v) return v.ratio == ratio and v.seed <= paper.seeds_at(opt, v.N) end)
local star_of = {}
local pdf = columns.open(opt.out .. "/fig3b.dat", {
  title = "Fig. 3b: pdf of eps pooled over the runs and seeds, m1/m2 = " .. ratio ..
          " (one block per N)\npdf_sym = (p(eps) + p(-eps))/2; kde = the kernel estimate of the symmetrised pdf used for eps*",
  params = paper.common_params { { "mass_ratio", ratio }, { "seeds", opt.seeds }, { "runs", opt.runs } },
  names = { "N", "eps", "pdf", "pdf_sym", "kde_eps", "kde" } })
local Nb = {}
for _, g in ipairs(groups) do
  local s = paper.point_summary(g)
  local d = s.total.pool
  star_of[g.N] = s.total.star
  local x, p = analysis.pdf(d)
  local at = {}
  local function key(v) return string.format("%.9f", v + 0.0) end      -- -0 and 0 alike
  for i, v in ipairs(x) do at[key(v)] = p[i] end
  local _, info = analysis.most_probable(d)
  -- every lattice value, with the kernel estimate interpolated on its grid
  for n = 0, g.N do
    local e = analysis.asymmetry_of(g.N, n)
    local pe = at[key(e)] or 0
    local pm = at[key(-e)] or 0
    local ae = math.abs(e)
    local j = math.min(#info.grid - 1, math.floor(ae / (info.grid[2] - info.grid[1])) + 1)
    local u = (ae - info.grid[j]) / (info.grid[j + 1] - info.grid[j])
    local kde = info.density[j] * (1 - u) + info.density[j + 1] * u
    pdf:row { g.N, e, pe, (pe + pm) / 2, e, kde }
  end
  pdf:blank(); pdf:blank()
  Nb[#Nb + 1] = g.N
end
pdf:close()

-- (a): the series (seed 1 of each N of S.series); (c): the flips in every
-- series, with more seeds for the N of S.flips, pooled per N
local runs_of = {}                          -- N -> list of seeds
local order = {}
for _, N in ipairs(S.series) do runs_of[N] = { 1 }; order[#order + 1] = N end
for _, N in ipairs(S.flips or {}) do
  if not runs_of[N] then runs_of[N] = {}; order[#order + 1] = N end
  for k = 1, S.flip_seeds do
    local seen = false
    for _, s0 in ipairs(runs_of[N]) do if s0 == k then seen = true end end
    if not seen then table.insert(runs_of[N], k) end
  end
end
table.sort(order)
local in_a = {}
for _, N in ipairs(S.series) do in_a[N] = true end
local flips = {}
-- fig3c.dat is written only when some run has a complete residence (a
-- file with no data row would be an empty block)
local surv
local function open_survival()
  surv = columns.open(opt.out .. "/fig3c.dat", {
    title = "Fig. 3c (beyond the paper): residence times between flips, m1/m2 = " .. ratio ..
            " (one block per N, pooled over its runs)\nS = fraction of residences >= tau (tau in collisions per particle)",
    params = paper.common_params { { "mass_ratio", ratio }, { "length", length } },
    names = { "N", "tau", "S" } })
end
local series_files = {}
local fig3c_index, fig3c_blocks = {}, 0
for _, N in ipairs(order) do
  local recs = {}
  for _, seed in ipairs(runs_of[N]) do
    local sys = { N = N, ratio = ratio, seed = seed }
    local sim = paper.system(sys)
    local opts = {}
    if seed == 1 and in_a[N] then
      local file = string.format("fig3a_N=%d.dat", N)
      series_files[#series_files + 1] = { N, file }
      opts = { path = opt.out .. "/" .. file,
        title = string.format("Fig. 3a: populations of the left compartment against time, N = %d, m1/m2 = %g", N, ratio),
        params = paper.params(sys, { { "every", S.every }, { "length", length } }) }
    end
    local rec = measure.series(sim, opts)
    rec:sample()
    sim:run { per_particle = length, every = S.every, call = function() rec:sample() end }
    rec:close()
    recs[#recs + 1] = rec
    sim:close()
  end
  -- flips of eps with thresholds at half the most probable value (of the
  -- point.lua runs of this N when there are some, else of these series)
  local star = star_of[N]
  if not star then
    local ds = {}
    for i, rec in ipairs(recs) do ds[i] = rec:distribution() end
    local d = analysis.pool(ds)
    d.N = N
    star = analysis.most_probable(d)
  end
  local list = {}
  if star > 0 then
    for i, rec in ipairs(recs) do list[i] = analysis.flips(rec.cpp, rec.eps, { h = star / 2 }) end
  end
  local pooled = analysis.pool_flips(list)
  if star == 0 then pooled.time = #recs * length end
  -- no flip: no mean residence (nan, not inf: it is longer than the runs)
  local mean = pooled.nflips > 0 and pooled.mean or 0 / 0
  flips[#flips + 1] = { N, star, star / 2, pooled.nflips, #pooled.residences, mean, #recs * length, #recs }
  -- a block only for an N with residences (an empty block would still
  -- count as an index): fig3c_index[N] is its index
  local tau, Sv = analysis.survival(pooled.residences)
  if #tau > 0 then
    if fig3c_blocks > 0 then surv:blank(); surv:blank() else open_survival() end
    fig3c_index[N], fig3c_blocks = fig3c_blocks, fig3c_blocks + 1
    for i = 1, #tau do surv:row { N, tau[i], Sv[i] } end
  end
end
if surv then surv:close() end
paper.write(opt.out .. "/fig3_flips.dat", {
  title = "flips between the asymmetric states in the series (hysteresis +-h, h = eps*/2; no flips counted when eps* = 0)\n" ..
          "mean_residence = total length / flips (collisions per particle), runs = seeds pooled\n" ..
          "nan: no flip seen (the mean residence is longer than the runs)",
  params = paper.common_params { { "mass_ratio", ratio }, { "length", length } },
  names = { "N", "eps_star", "h", "flips", "residences", "mean_residence", "total_length", "runs" }, rows = flips })
print(string.format("# Fig. 3 (%s): m1/m2 = %g; flips in runs of %g collisions per particle", opt.mode, ratio, length))
print("#    N    eps*      h  runs  flips  mean residence (coll./particle)")
for _, f in ipairs(flips) do
  print(string.format("%6d %7.4f %6.4f %5d %6d  %s", f[1], f[2], f[3], f[8], f[4],
                      f[4] == 0 and "-" or string.format("%.0f", f[6])))
end

local pa, pb, pc = {}, {}, {}
-- one colour per N in all three panels (gnuplot's own cycle would give
-- N = 800 a different colour in each)
local series_Ns, flip_Ns = {}, {}
for i, sf in ipairs(series_files) do series_Ns[i] = sf[1] end
for i, f in ipairs(flips) do flip_Ns[i] = f[1] end
local colour = paper.N_colours(series_Ns, Nb, flip_Ns)
for _, sf in ipairs(series_files) do
  local N, file = sf[1], sf[2]
  pa[#pa + 1] = string.format("'%s' u 1:($5 - %g) w l lw 1 lc rgb '%s' t 'N = %d'", file,
                              (N - math.floor(N / 2 + 0.5)) / 2, colour(N), N)
end
for _, f in ipairs(flips) do
  if fig3c_index[f[1]] then
    pc[#pc + 1] = string.format("'fig3c.dat' index %d u 2:3 w lp pt 7 ps 0.6 lc rgb '%s' t 'N = %d (mean %.0f)'",
                                fig3c_index[f[1]], colour(f[1]), f[1], f[6])
  end
end
-- no flips (a short run, or below the transition): an empty panel that
-- says so, on ranges of its own (an autoscaled constant has none)
local no_flips = #pc == 0
if no_flips then pc[1] = "0.5 w l lc rgb 'white' notitle" end
for i, N in ipairs(Nb) do
  pb[#pb + 1] = string.format("'fig3b.dat' index %d u 2:6 w l lw 1.5 lc rgb '%s' t 'N = %d'", i - 1, colour(N), N)
end
local fig = paper.figure(opt)
fig:draw("fig3.gp", fig:head("fig3.png", 1500, 480) .. string.format([[
set multiplot layout 1,3 title "%s"
set title "(a) %s"
set xlabel "t (collisions per particle)"; set ylabel "N_2^{left} − N_2/2 (grains)"; set key top right font ",8"
set arrow 1 from graph 0, first 0 to graph 1, first 0 nohead dt 2
plot %s
unset arrow 1
set title "(b) %s"
set xlabel "ε"; set ylabel "p(ε)"; set xrange [-0.5:0.5]; set yrange [0:*]
plot %s
set title "(c) %s"
set autoscale; set xlabel "τ (collisions per particle)"; set ylabel "S(τ), fraction of residences ≥ τ"; set logscale y
%splot %s
unset multiplot
]], fig:title(string.format("Fig. 3 (demon, %s): m_1/m_2 = %g, α = 0.9", opt.mode, ratio),
              string.format("m_1/m_2 = %g", ratio)),
    fig:title("light grains on the left, minus N_2/2", "light grains on the left"), table.concat(pa, ", \\\n     "),
    fig:title("pdf of ε (pooled over seeds; kernel estimate, width 1/(4√N))", "pdf of ε"), table.concat(pb, ", \\\n     "),
    fig:title("residence times between flips", "residence times"),
    no_flips and "set xrange [0:1]; set yrange [0.01:1]; set label 1 'no flips in these runs' at graph 0.5, 0.5 center\n" or "",
    table.concat(pc, ", \\\n     ")))
local files = { "fig3b.dat", "fig3_flips.dat", fig:name("fig3.gp"), fig:name("fig3.png") }
if surv then table.insert(files, 2, "fig3c.dat") end
for _, f in ipairs(series_files) do files[#files + 1] = f[2] end
paper.finish(opt, t0, files)
