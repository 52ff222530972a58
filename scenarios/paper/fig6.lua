-- SPDX-License-Identifier: GPL-3.0-or-later
-- fig6.lua — Fig. 6 of Barrat & Trizac (2003): (a) density and (b)
-- temperature profiles of each species in each compartment, for N = 1000,
-- m1 = 2 m2: the x-averages eta_i^l(y), eta_i^r(y) (over 0 < x < S/2 and
-- S/2 < x < S) of the coarse-grained packing fractions, divided by the
-- mean packing eta0 = 0.015, and the temperatures of the same strips.
--
--   demon scenarios/paper/fig6.lua [quick|smoke] [OUTDIR] [N=1000] [ratio=2] [seed=1]
--         [warm=C] [length=C] [ny=25]
--
-- As in the paper the profiles are averaged over one run between two
-- flips: after `warm` collisions per particle (to reach the asymmetric
-- state), snapshots every collision per particle until the system flips
-- (hysteresis at +-h, h = |eps|/2 at the start) or `length` is reached.  The
-- dense compartment is put on the left (mirrored if needed).
--   full : warm 5000, length 5e4 collisions per particle: about 1.5 min of one core.
--   quick: warm 2000, length 4000: about 15 s.    smoke: N = 100, a second.
-- Writes fig6.dat (one row per height), fig6.gp, fig6.png.

local paper = require "demon.paper"
local measure = require "demon.measure"
local t0 = paper.clock()
local args = require "demon.args"
local opt = paper.options(arg, {
  about = "Fig. 6 of Barrat & Trizac (2003): density and temperature profiles of each species in each compartment.",
  modes = { full = "about 1.5 min of one core", quick = "about 15 s", smoke = "a second" },
  keys = { { "N", { full = 1000, quick = 1000, smoke = 100 }, "the number of grains", args.whole(2) },
           { "ratio", 2, "the mass ratio m1/m2", args.positive },
           { "seed", 1, "the seed", args.whole(0) },
           { "warm", { full = 5000, quick = 2000, smoke = 50 }, "collisions per particle to reach the asymmetric state", args.nonnegative },
           { "length", { full = 50000, quick = 4000, smoke = 50 }, "collisions per particle averaged at most (until a flip)", args.positive },
           { "nx", 2, "bins across the box", args.whole(1) },
           { "ny", 25, "bins up the box", args.whole(1) },
           { "h", "|eps|/2 at the start", "the hysteresis of a flip", args.positive } },
})
local sys = { N = opt.N, ratio = opt.ratio, seed = opt.seed }
local sim = paper.system(sys)
sim:run { per_particle = opt.warm }
local eps0 = sim:asymmetry()
local h = opt.given.h and opt.h or math.max(math.abs(eps0) / 2, 0.02)
local acc = measure.fields(sim, { nx = opt.nx, ny = opt.ny, align = true, h = h })
local state = eps0 > h and 1 or eps0 < -h and -1 or 0
local flipped, averaged = false, 0
while averaged < opt.length and not flipped do
  local chunk = math.min(500, opt.length - averaged)
  local start = sim:per_particle()
  sim:run { per_particle = chunk, every = 1, call = function(s)
    if flipped then return end
    local e = s:asymmetry()
    local new = e > h and 1 or e < -h and -1 or state
    if state ~= 0 and new ~= state then flipped = true return end
    state = new
    acc:sample()
  end }
  averaged = averaged + (sim:per_particle() - start)
end
acc.f:detach()
local g = acc:grids()
local prof = measure.profiles(g)
local eta0 = paper.defaults.packing
local names = { "y" }
local rows = {}
for _, sp in ipairs { "heavy", "light", "all" } do
  for _, q in ipairs { "eta_l", "eta_r", "T_l", "T_r", "Tx_l", "Tx_r", "Ty_l", "Ty_r" } do
    names[#names + 1] = q .. "_" .. sp
  end
end
for _, r in ipairs(prof) do
  local row = { r.y }
  for _, sp in ipairs { "heavy", "light", "all" } do
    local p = r[sp]
    for _, q in ipairs { p.eta_l / eta0, p.eta_r / eta0, p.T_l, p.T_r, p.Tx_l, p.Tx_r, p.Ty_l, p.Ty_r } do
      row[#row + 1] = q
    end
  end
  rows[#rows + 1] = row
end
local c = sim:counts()
paper.write(opt.out .. "/fig6.dat", {
  title = string.format("Fig. 6: profiles of each compartment, N = %d, m1/m2 = %g; eta in units of eta0 = %g, " ..
                        "T in units of m2 v0^2\naveraged over %d snapshots (%.0f collisions per particle) %s; dense side on the left",
                        opt.N, opt.ratio, eta0, g.all.samples, averaged,
                        flipped and "up to the first flip" or "without a flip"),
  params = paper.params(sys, { { "warm", opt.warm }, { "length", opt.length }, { "averaged", averaged },
                               { "flipped", flipped and 1 or 0 }, { "h", h }, { "ny", opt.ny },
                               { "eps_start", eps0 } }),
  names = names, rows = rows })
print(string.format("# Fig. 6 (%s): N = %d, m1/m2 = %g: averaged %.0f collisions per particle %s (eps at start %+.3f)",
                    opt.mode, opt.N, opt.ratio, averaged, flipped and "until a flip" or "without a flip", eps0))
-- compartment means, dense side (left) first
local function strip_mean(sp, q)
  local s = 0
  for _, r in ipairs(prof) do s = s + r[sp][q] end
  return s / #prof
end
print("#        eta_l/eta0  eta_r/eta0    T_l      T_r")
for _, sp in ipairs { "heavy", "light" } do
  print(string.format("# %-6s %10.3f %10.3f %8.4f %8.4f", sp, strip_mean(sp, "eta_l") / eta0,
                      strip_mean(sp, "eta_r") / eta0, strip_mean(sp, "T_l"), strip_mean(sp, "T_r")))
end
local fig = paper.figure(opt)
local heavy, light = paper.colours.heavy, paper.colours.light
local function curves(left, right)        -- columns of heavy left, right; light 8 columns on
  return string.format("'fig6.dat' u 1:%d w lp pt 7 lc rgb '%s' t 'heavy, left', '' u 1:%d w lp pt 6 lc rgb '%s' dt 2 t 'heavy, right', \\\n" ..
                       "     '' u 1:%d w lp pt 5 lc rgb '%s' t 'light, left', '' u 1:%d w lp pt 4 lc rgb '%s' dt 2 t 'light, right'",
                       left, heavy, right, heavy, left + 8, light, right + 8, light)
end
fig:draw("fig6.gp", fig:head("fig6.png", 1200, 500) .. string.format([[
set multiplot layout 1,2 title "%s"
set xlabel "y/L"; set key top left font ",9"
set arrow 1 from 0.4, graph 0 to 0.4, graph 1 nohead dt 3
set title "(a) %s"; set ylabel "η_i/η_0"
plot %s
set title "(b) %s"; set ylabel "T_i / (m_2 v_0^2)"
plot %s
unset multiplot
]], fig:title(string.format("Fig. 6 (demon, %s): N = %d, m_1 = %g m_2; dense compartment on the left; separator for y > 0.4 L",
                            opt.mode, opt.N, opt.ratio), string.format("N = %d, m_1 = %g m_2; dense side on the left", opt.N, opt.ratio)),
    fig:title("packing fraction η_i(y)/η_0, η_0 = " .. eta0, "packing fraction"), curves(2, 3),
    fig:title("temperature T_i(y)", "temperature"), curves(4, 5)))
print(string.format("# final populations: left %d (heavy %d), right %d (heavy %d)", c[1].total, c[1].heavy,
                    c[2].total, c[2].heavy))
paper.finish(opt, t0, { "fig6.dat", fig:name("fig6.gp"), fig:name("fig6.png") })
