-- SPDX-License-Identifier: GPL-3.0-or-later
-- fig2.lua — Fig. 2 of Barrat & Trizac (2003): the asymmetry |<eps>|,
-- |<eps_1>| (heavy), |<eps_2>| (light) for a given simulation time,
-- (a) against N for three mass ratios, (b) against the mass ratio at
-- N = 1000; alpha_ij = 0.9, y0 = 0.4 L, packing 0.015, L = S.
--
--   demon scenarios/paper/fig2.lua [quick|smoke] [OUTDIR] [runs=DIR] [jobs=K] [seeds=S]
--
-- Every point is an independent run of point.lua (warm-up, then cpp
-- collisions per particle sampled every one), run by demon sweep on all
-- cores; the runs land in runs=DIR (default OUTDIR/runs) and are reused by
-- fig3, fig4 and flux when given the same folder.
--   full : N = 200..1600 step 200 and 700, 750, 900, m1/m2 = 2, 3, 5, 4 seeds, 2e4 coll./particle;
--          (b) N = 1000, m1/m2 = 1, 1.5, 2, 2.5, 3, 4, 5: 148 runs, 1.3e9
--          collisions, about 1 h of one core here (half that on two).
--   quick: N = 200..1200 step 200, 1 seed, 2000 coll./particle, (b) at N = 1000:
--          about 40 s of one core.
--   smoke: a few seconds (for the tests).
-- Writes fig2a.dat, fig2b.dat, fig2.gp and, with gnuplot, fig2.png.

local paper = require "demon.paper"
local columns = require "demon.columns"
local t0 = paper.clock()
local opt = paper.runs_options(arg, {
  about = "Fig. 2 of Barrat & Trizac (2003): the asymmetry against N for three mass ratios, and against the mass ratio at N = 1000.",
  modes = { full = "148 runs of point.lua, about 1 h of one core (half that on two; 0 s for the runs there are)",
            quick = "about 40 s of one core", smoke = "a few seconds (for the tests)" },
})
local sets = {
  full  = { Ns = { 200, 400, 600, 700, 750, 800, 900, 1000, 1200, 1400, 1600 }, ratios = { 2, 3, 5 },
            Nb = 1000, ratios_b = { 1, 1.5, 2, 2.5, 3, 4, 5 } },
  quick = { Ns = { 200, 400, 600, 800, 1000, 1200 }, ratios = { 2, 3, 5 },
            Nb = 1000, ratios_b = { 1, 2, 3, 4, 5 } },
  smoke = { Ns = { 40, 80 }, ratios = { 2, 5 }, Nb = 80, ratios_b = { 1, 2, 5 } },
}
local S = sets[opt.mode]
paper.sweep_points(opt, opt.runs, S.Ns, S.ratios, opt.seeds, arg)
paper.sweep_points(opt, opt.runs, { S.Nb }, S.ratios_b, opt.seeds, arg)

local len = paper.run_length[opt.mode]
local cpp = opt.cpp or len.cpp
local function wanted(list, v) for _, x in ipairs(list) do if x == v then return true end end end
local groups = paper.point_runs(opt.runs, function(v) return v.seed <= opt.seeds end)

local names = { "N", "ratio", "runs",
  "abs_mean", "abs_mean_err", "abs_mean_heavy", "abs_mean_heavy_err", "abs_mean_light", "abs_mean_light_err",
  "mean_abs", "mean_abs_heavy", "mean_abs_light", "star", "star_heavy", "star_light" }
local function row(s)
  return { s.N, s.ratio, s.runs,
    s.total.abs_mean, s.total.abs_mean_err, s.heavy.abs_mean, s.heavy.abs_mean_err,
    s.light.abs_mean, s.light.abs_mean_err,
    s.total.mean_abs, s.heavy.mean_abs, s.light.mean_abs, s.total.star, s.heavy.star, s.light.star }
end
local params = paper.common_params { { "cpp", cpp }, { "warm", opt.warm or len.warm },
                                     { "seeds", opt.seeds }, { "mode", opt.mode }, { "runs", opt.runs } }

local a, b = {}, {}
local by_ratio = {}
for _, g in ipairs(groups) do
  local s = paper.point_summary(g)
  if wanted(S.ratios, g.ratio) and wanted(S.Ns, g.N) then
    a[#a + 1] = row(s)
    by_ratio[g.ratio] = true
  end
  if g.N == S.Nb and wanted(S.ratios_b, g.ratio) then b[#b + 1] = row(s) end
end
-- (a) in blocks by mass ratio (gnuplot: index 0, 1, 2)
local wa = columns.open(opt.out .. "/fig2a.dat", {
  title = "Fig. 2a: asymmetry for a given simulation time vs N (blocks: one per mass ratio)\n" ..
          "abs_mean = mean over runs of |<eps>| of each run (+- standard error); mean_abs = <|eps|>; star = eps*\n" ..
          "nan: no error (a single run)",
  params = params, names = names })
local last
for _, r in ipairs(a) do
  if last and r[2] ~= last then wa:blank(); wa:blank() end
  wa:row(r)
  last = r[2]
end
wa:close()
paper.write(opt.out .. "/fig2b.dat", {
  title = "Fig. 2b: asymmetry for a given simulation time vs mass ratio, N = " .. S.Nb .. "\nnan: no error (a single run)",
  params = params, names = names, rows = b })

-- print the table
print(string.format("# Fig. 2 (%s): |<eps>| after %d collisions per particle, mean of %d run(s)", opt.mode, cpp, opt.seeds))
print("#     N  m1/m2   |<eps>|  |<eps_1>|  |<eps_2>|")
for _, r in ipairs(a) do print(string.format("%7d %6g %9.4f %10.4f %10.4f", r[1], r[2], r[4], r[6], r[8])) end
for _, r in ipairs(b) do print(string.format("%7d %6g %9.4f %10.4f %10.4f   (b)", r[1], r[2], r[4], r[6], r[8])) end

local ratios = {}
for _, q in ipairs(S.ratios) do if by_ratio[q] then ratios[#ratios + 1] = q end end
local plot_a = {}
local colours = { "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e" }
for i, q in ipairs(ratios) do
  local c = colours[(i - 1) % #colours + 1]
  local block = {}
  for _, r in ipairs(a) do if r[2] == q then block[#block + 1] = r end end
  plot_a[#plot_a + 1] = string.format(
    "'fig2a.dat' index %d %s lc rgb '%s' pt 7 t 'heavy |⟨ε_1⟩|, m_1/m_2 = %g', " ..
    "'' index %d %s lc rgb '%s' pt 6 dt 2 t 'light |⟨ε_2⟩|, m_1/m_2 = %g', " ..
    "'' index %d u 1:4 w lp lc rgb '%s' pt 2 dt 3 t 'all |⟨ε⟩|, m_1/m_2 = %g'",
    i - 1, paper.errors_using(1, 6, 7, paper.column(block, 7)), c, q,
    i - 1, paper.errors_using(1, 8, 9, paper.column(block, 9)), c, q, i - 1, c, q)
end
local function curve_b(y, e) return paper.errors_using(2, y, e, paper.column(b, e)) end
local fig = paper.figure(opt)
fig:draw("fig2.gp", fig:head("fig2.png", 1200, 500) .. string.format([[
set multiplot layout 1,2 title "%s"
set xlabel "N (grains)"; set ylabel "|⟨ε⟩|, |⟨ε_i⟩|"; set key top left font ",8"; set yrange [0:*]
set title "(a) against N"
plot %s
set title "(b) against the mass ratio, N = %d"
set xlabel "m_1/m_2"
plot 'fig2b.dat' %s pt 7 lc rgb '%s' t 'heavy |⟨ε_1⟩|', '' %s pt 6 dt 2 lc rgb '%s' t 'light |⟨ε_2⟩|', \
     '' %s pt 2 dt 3 lc rgb '%s' t 'all |⟨ε⟩|'
unset multiplot
]], fig:title(string.format("Fig. 2 (demon, %s): |⟨ε⟩| after %d collisions per particle, α = 0.9, y_0 = 0.4 L",
                            opt.mode, cpp), string.format("|⟨ε⟩| after %d collisions per particle", cpp)),
    table.concat(plot_a, ", \\\n     "), S.Nb,
    curve_b(6, 7), paper.colours.heavy, curve_b(8, 9), paper.colours.light, curve_b(4, 5), paper.colours.all))
paper.finish(opt, t0, { "fig2a.dat", "fig2b.dat", fig:name("fig2.gp"), fig:name("fig2.png") })
