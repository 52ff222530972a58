-- SPDX-License-Identifier: GPL-3.0-or-later
-- fig5.lua — Fig. 5 of Barrat & Trizac (2003): typical instantaneous
-- snapshots, heavy grains (species 1) as pluses, light ones as circles:
-- N = 650 and 850 at m1 = 3 m2, N = 1000 at m1 = 2 m2 and at m1 = 5 m2.
--
--   demon scenarios/paper/fig5.lua [quick|smoke] [OUTDIR] [length=C] [seed=S]
--
-- Each system runs `length` collisions per particle from the symmetric
-- start (full: 10^4, about 1 min of one core; quick: 3000, about 15 s;
-- smoke: 50), then its configuration is written as columns
-- (fig5_N=..._ratio=....dat: x y vx vy species compartment) and as an
-- extended-XYZ frame for OVITO (....xyz).  Writes fig5.gp and fig5.png.

local paper = require "demon.paper"
local measure = require "demon.measure"
local t0 = paper.clock()
local args = require "demon.args"
local opt = paper.options(arg, {
  about = "Fig. 5 of Barrat & Trizac (2003): snapshots of four systems (N = 650, 850 at m1 = 3 m2; N = 1000 at 2 and 5).",
  modes = { full = "about 1 min of one core", quick = "about 15 s", smoke = "a second" },
  keys = { { "length", { full = 10000, quick = 3000, smoke = 50 }, "collisions per particle before the snapshot", args.nonnegative },
           { "seed", 1, "the seed of each system", args.whole(0) } },
})
local cases = opt.mode == "smoke" and { { 65, 3 }, { 85, 3 }, { 100, 2 }, { 100, 5 } }
              or { { 650, 3 }, { 850, 3 }, { 1000, 2 }, { 1000, 5 } }
local files, panels = {}, {}
print(string.format("# Fig. 5 (%s): snapshots after %d collisions per particle", opt.mode, opt.length))
print("#     N  m1/m2   eps    eps_1   eps_2")
for _, c in ipairs(cases) do
  local sys = { N = c[1], ratio = c[2], seed = opt.seed }
  local sim = paper.system(sys)
  sim:run { per_particle = opt.length }
  local base = string.format("fig5_N=%d_ratio=%g", c[1], c[2])
  local eps, by = sim:asymmetry()
  measure.snapshot(sim, opt.out .. "/" .. base .. ".dat", {
    title = string.format("Fig. 5: snapshot, N = %d, m1/m2 = %g, after %d collisions per particle", c[1], c[2], opt.length),
    params = paper.params(sys, { { "length", opt.length }, { "eps", eps }, { "eps_heavy", by.heavy },
                                 { "eps_light", by.light } }) })
  measure.xyz(sim, opt.out .. "/" .. base .. ".xyz")
  files[#files + 1] = base .. ".dat"
  files[#files + 1] = base .. ".xyz"
  print(string.format("%7d %6g %+6.3f %+7.3f %+7.3f", c[1], c[2], eps, by.heavy, by.light))
  local W, H = sim:box()
  local title = string.format("N = %d, m_1 = %g m_2: ε = %+.3f, ε_1 = %+.3f, ε_2 = %+.3f", c[1], c[2], eps, by.heavy, by.light)
  if opt.size == "slide" then title = string.format("N = %d, m_1 = %g m_2: ε = %+.2f", c[1], c[2], eps) end
  panels[#panels + 1] = string.format([[
set title "%s"
set xrange [0:%g]; set yrange [0:%g]
set object 1 rect from %g, %g to %g, %g fs solid fc rgb 'black' lw 0 front
plot '%s.dat' u ($5 == 1 ? $1 : 1/0):2 w p pt 1 ps 0.5 lc rgb '#b2182b' t 'heavy', \
     '' u ($5 == 2 ? $1 : 1/0):2 w p pt 6 ps 0.4 lc rgb '#2166ac' t 'light'
]], title:gsub("%-", "−"), W, H, W / 2 - 0.2, 0.4 * H, W / 2 + 0.2, H, base)
  sim:close()
end
local fig = paper.figure(opt)
fig:draw("fig5.gp", fig:head("fig5.png", 1000, 1000) .. string.format([[
set multiplot layout 2,2 title "%s"
set size ratio -1; unset key; set xlabel "x/σ"; set ylabel "y/σ"
]], fig:title(string.format("Fig. 5 (demon, %s): snapshots after %d collisions per particle (+ heavy, o light)",
                            opt.mode, opt.length), "+ heavy, o light")) .. table.concat(panels) .. "unset multiplot\n")
files[#files + 1] = fig:name("fig5.gp")
files[#files + 1] = fig:name("fig5.png")
paper.finish(opt, t0, files)
