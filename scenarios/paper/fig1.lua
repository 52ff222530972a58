-- SPDX-License-Identifier: GPL-3.0-or-later
-- fig1.lua — Fig. 1 of Barrat & Trizac (2003): the set-up, drawn from the
-- geometry of the simulation itself (sim:box, sim:separators, sim:walls):
-- an S x L box, saw-tooth walls at the bottom and the top moving inwards
-- at v0, elastic sides, a separator at x = S/2 from y0 = 0.4 L to the top;
-- the grains of a fresh system (N = 1000, heavy +, light o) in the back.
--
--   demon scenarios/paper/fig1.lua [quick|smoke] [OUTDIR] [N=1000]
--
-- No dynamics: a fraction of a second in every mode.  Writes
-- fig1_geometry.dat (segments: x1 y1 x2 y2 kind), fig1_grains.dat (the
-- initial configuration), fig1.gp, fig1.png.

local paper = require "demon.paper"
local measure = require "demon.measure"
local t0 = paper.clock()
local args = require "demon.args"
local opt = paper.options(arg, {
  about = "Fig. 1 of Barrat & Trizac (2003): the set-up, drawn from the simulation's own geometry.",
  modes = { full = "no dynamics: a fraction of a second", quick = "the same as full",
            smoke = "the same as full" },
  keys = { { "N", 1000, "the grains drawn", args.whole(2) },
           { "ratio", 3, "the mass ratio m1/m2", args.positive } },
})
local sys = { N = opt.N, ratio = opt.ratio, seed = 1 }
local sim = paper.system(sys)
local W, H = sim:box()
local walls = sim:walls()
local segs = {}
local kinds = { elastic = 1, sawtooth = 2, separator = 3 }
local function kind_of(w) return type(w) == "table" and "sawtooth" or w end
-- the four sides
segs[#segs + 1] = { 0, 0, W, 0, kind_of(walls.bottom) }
segs[#segs + 1] = { 0, H, W, H, kind_of(walls.top) }
segs[#segs + 1] = { 0, 0, 0, H, kind_of(walls.left) }
segs[#segs + 1] = { W, 0, W, H, kind_of(walls.right) }
for _, s in ipairs(sim:separators()) do
  segs[#segs + 1] = { s.x * W, s.from * H, s.x * W, s.to * H, "separator" }
end
local rows = {}
for _, s in ipairs(segs) do rows[#rows + 1] = { s[1], s[2], s[3], s[4], kinds[s[5]] or 0 } end
paper.write(opt.out .. "/fig1_geometry.dat", {
  title = "Fig. 1: the set-up; kind 1 = elastic side, 2 = saw-tooth wall, 3 = separator",
  params = paper.params(sys, { { "width", W }, { "height", H } }),
  names = { "x1", "y1", "x2", "y2", "kind" }, rows = rows })
measure.snapshot(sim, opt.out .. "/fig1_grains.dat", { title = "Fig. 1: the initial grains", params = paper.params(sys) })
local sep = sim:separators()[1]
local v0 = type(walls.bottom) == "table" and walls.bottom.sawtooth or 0
-- saw-teeth along the vibrating walls, and arrows for their velocity
local teeth = {}
local n = 24
for i = 0, n - 1 do
  local x0, x1 = i * W / n, (i + 1) * W / n
  teeth[#teeth + 1] = string.format("%g %g\n%g %g\n%g %g\n", x0, -0.03 * H, x1, -0.005 * H, x1, -0.03 * H)
end
local top = {}
for i = 0, n - 1 do
  local x0, x1 = i * W / n, (i + 1) * W / n
  top[#top + 1] = string.format("%g %g\n%g %g\n%g %g\n", x0, 1.03 * H, x1, 1.005 * H, x1, 1.03 * H)
end
-- a drawing, not a graph: no border, no tics, so no axis labels; S and L
-- are marked on the box itself
local fig = paper.figure(opt)
fig:draw("fig1.gp", fig:head("fig1.png", 800, 860) .. string.format([[
$bottom << EOD
%sEOD
$top << EOD
%sEOD
set title "%s"
set size ratio -1; unset key; unset xtics; unset ytics; unset border
set xrange [-0.12*%g:1.12*%g]; set yrange [-0.12*%g:1.12*%g]
set arrow 1 from 0.5*%g, -0.1*%g to 0.5*%g, -0.04*%g lw 2 lc rgb 'black' filled
set arrow 2 from 0.5*%g, 1.1*%g to 0.5*%g, 1.04*%g lw 2 lc rgb 'black' filled
set label 1 "saw-tooth wall, velocity v_0 upwards" at 0.53*%g, -0.08*%g
set label 2 "saw-tooth wall, velocity v_0 downwards" at 0.53*%g, 1.08*%g
set label 3 "separator" at %g + 0.02*%g, 0.8*%g
set label 4 "y_0" at %g + 0.02*%g, %g
set label 5 "left" at 0.22*%g, 0.95*%g font ",14"
set label 6 "right" at 0.72*%g, 0.95*%g font ",14"
set label 7 "elastic" at -0.1*%g, 0.5*%g rotate by 90
set label 8 "elastic" at 1.04*%g, 0.5*%g rotate by 90
set label 9 "S" at 0.3*%g, -0.06*%g center front
set label 10 "L" at -0.05*%g, 0.3*%g center front
plot 'fig1_grains.dat' u ($5 == 1 ? $1 : 1/0):2 w p pt 1 ps 0.35 lc rgb '#e0a0a0', \
     '' u ($5 == 2 ? $1 : 1/0):2 w p pt 6 ps 0.3 lc rgb '#a0b8e0', \
     'fig1_geometry.dat' u 1:2:($3-$1):($4-$2):5 w vectors nohead lw 3 lc variable, \
     $bottom w l lc rgb 'black', $top w l lc rgb 'black'
]], table.concat(teeth, "\n"), table.concat(top, "\n"),
    fig:title(string.format("Fig. 1 (demon): the set-up — S × L = %.1f σ × %.1f σ, N = %d, y_0 = %.2f L, v_0 = %g",
                            W, H, opt.N, sep.from, v0),
              string.format("S × L = %.0f σ × %.0f σ, N = %d", W, H, opt.N)),
    W, W, H, H,  W, H, W, H,  W, H, W, H,  W, H,  W, H,
    sep.x * W, W, H,  sep.x * W, W, sep.from * H,  W, H,  W, H,  W, H,  W, H,  W, H,  W, H))
sim:close()
paper.finish(opt, t0, { "fig1_geometry.dat", "fig1_grains.dat", fig:name("fig1.gp"), fig:name("fig1.png") })
