-- SPDX-License-Identifier: GPL-3.0-or-later
-- fig4.lua — Fig. 4 of Barrat & Trizac (2003), m1 = 5 m2, alpha_ij = 0.9:
-- (a) <|eps_i|> and |<eps_i>| against N; (b) the most probable values
-- eps_i* against <|eps_i|>, both against N.  eps* is exactly 0 below the
-- transition and positive above: the transition point N* is where the
-- heavy species' eps_1* leaves 0.
--
--   demon scenarios/paper/fig4.lua [quick|smoke] [OUTDIR] [runs=DIR] [jobs=K] [seeds=S]
--         [ratio=5] [Ns=200,400,...]
--
--   full : point.lua runs N = 200..1600 step 200 and 700, 750, 900, 4 seeds, 2e4 collisions per
--          particle (the runs of fig2 when runs= is the same folder; else about
--          17 min of one core).
--   quick: N = 200..1200 step 200, 1 seed, 2000 coll./particle: about 15 s.
--   smoke: a few seconds.
-- eps* is estimated on the pdf pooled over seeds (demon.analysis, kernel
-- bandwidth 1/(4 sqrt(N_i))), with a leave-one-seed-out jackknife error.
-- Writes fig4.dat, fig4.gp, fig4.png, and prints N* (the first N with
-- eps_1* > 0 and the last with eps_1* = 0 before it).

local paper = require "demon.paper"
local t0 = paper.clock()
local args = require "demon.args"
local opt = paper.runs_options(arg, {
  about = "Fig. 4 of Barrat & Trizac (2003), m1 = 5 m2: <|eps_i|>, |<eps_i>| and eps_i* against N; the transition N*.",
  modes = { full = "44 runs of point.lua (N = 200..1600, 4 seeds, 2e4 coll./particle): about 17 min of one core (0 s for the runs of fig2 in the same runs=)",
            quick = "N = 200..1200, 1 seed, 2000 coll./particle: about 15 s of one core",
            smoke = "a few seconds" },
  keys = { { "ratio", 5, "the mass ratio m1/m2", args.positive },
           { "Ns", "the mode's", "the N of the runs instead of the mode's", args.list(args.whole(2)) } },
})
local ratio = opt.ratio
local sets = {
  full  = { 200, 400, 600, 700, 750, 800, 900, 1000, 1200, 1400, 1600 },
  quick = { 200, 400, 600, 800, 1000, 1200 },
  smoke = { 40, 80 },
}
local Ns = opt.given.Ns and opt.Ns or sets[opt.mode]
paper.sweep_points(opt, opt.runs, Ns, { ratio }, opt.seeds, arg)
local want = {}
for _, N in ipairs(Ns) do want[N] = true end
local groups = paper.point_runs(opt.runs, function(v) return v.ratio == ratio and v.seed <= opt.seeds and want[v.N] end)

local rows = {}
for _, g in ipairs(groups) do
  local s = paper.point_summary(g)
  local r = { g.N, s.runs }
  for _, w in ipairs { "total", "heavy", "light" } do
    local q = s[w]
    for _, v in ipairs { q.abs_mean, q.abs_mean_err, q.mean_abs, q.mean_abs_err, q.star, q.star_err, q.dip } do
      r[#r + 1] = v
    end
  end
  rows[#rows + 1] = r
end
local names = { "N", "runs" }
for _, w in ipairs { "", "_heavy", "_light" } do
  for _, q in ipairs { "abs_mean", "abs_mean_err", "mean_abs", "mean_abs_err", "star", "star_err", "dip" } do
    names[#names + 1] = q .. w
  end
end
paper.write(opt.out .. "/fig4.dat", {
  title = "Fig. 4: order parameters against N, m1/m2 = " .. ratio .. "\n" ..
          "abs_mean = |<eps>| per run (mean over runs +- error), mean_abs = <|eps|>, star = eps* of the pooled pdf " ..
          "(+- jackknife over runs), dip = 1 - f(0)/f(eps*) of its kernel estimate\nnan: no error (a single run)",
  params = paper.common_params { { "mass_ratio", ratio }, { "seeds", opt.seeds }, { "runs", opt.runs },
                                 { "cpp", opt.cpp or paper.run_length[opt.mode].cpp } },
  names = names, rows = rows })

-- N*: between the last N with eps_1* = 0 and the first above it with eps_1* > 0
local below, above
for _, r in ipairs(rows) do
  local star = r[2 + 7 + 5]
  if star > 0 and not above then above = r[1] end
  if star == 0 then below, above = r[1], nil end
end
print(string.format("# Fig. 4 (%s): m1/m2 = %g, %d seed(s)", opt.mode, ratio, opt.seeds))
print("#     N   <|eps_1|>  |<eps_1>|   eps_1*    <|eps_2|>  |<eps_2>|   eps_2*     eps*")
for _, r in ipairs(rows) do
  print(string.format("%7d %10.4f %10.4f %8.4f   %10.4f %10.4f %8.4f %8.4f", r[1], r[12], r[10], r[14],
                      r[19], r[17], r[21], r[7]))
end
local nstar = above and string.format("N* between %s and %d", below and tostring(below) or "?", above)
              or "no transition in this range of N"
paper.note("# heavy species: %s", nstar)

-- the errors exist only with several seeds: bars where they do
local function curve(y, e) return paper.errors_using(1, y, e, paper.column(rows, e)) end
local fig = paper.figure(opt)
local heavy, light = paper.colours.heavy, paper.colours.light
local nstar_text = nstar:gsub("N%*", "N^*")
fig:draw("fig4.gp", fig:head("fig4.png", 1200, 500) .. string.format([[
set multiplot layout 1,2 title "%s"
set xlabel "N (grains)"; set key top left font ",9"; set yrange [0:*]
set title "(a) %s"; set ylabel "⟨|ε_i|⟩, |⟨ε_i⟩|"
plot 'fig4.dat' %s pt 7 lc rgb '%s' t '⟨|ε_1|⟩ heavy', '' %s pt 6 dt 2 lc rgb '%s' t '|⟨ε_1⟩| heavy', \
     '' %s pt 5 lc rgb '%s' t '⟨|ε_2|⟩ light', '' %s pt 4 dt 2 lc rgb '%s' t '|⟨ε_2⟩| light'
set title "(b) %s"; set ylabel "ε_i^*, ⟨|ε_i|⟩"
plot 'fig4.dat' %s pt 7 lc rgb '%s' t 'ε_1^* heavy', '' u 1:12 w lp pt 6 dt 2 lc rgb '%s' t '⟨|ε_1|⟩ heavy', \
     '' %s pt 5 lc rgb '%s' t 'ε_2^* light', '' u 1:19 w lp pt 4 dt 2 lc rgb '%s' t '⟨|ε_2|⟩ light'
unset multiplot
]], fig:title(string.format("Fig. 4 (demon, %s): m_1/m_2 = %g, α = 0.9; %s", opt.mode, ratio, nstar_text),
              string.format("m_1/m_2 = %g: %s", ratio, nstar_text)),
    fig:title("mean absolute and absolute mean asymmetry", "⟨|ε_i|⟩ and |⟨ε_i⟩|"),
    curve(12, 13), heavy, curve(10, 11), heavy, curve(19, 20), light, curve(17, 18), light,
    fig:title("most probable ε_i^* and ⟨|ε_i|⟩", "ε_i^* and ⟨|ε_i|⟩"),
    curve(14, 15), heavy, heavy, curve(21, 22), light, light))
paper.finish(opt, t0, { "fig4.dat", fig:name("fig4.gp"), fig:name("fig4.png") })
