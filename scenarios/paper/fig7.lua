-- SPDX-License-Identifier: GPL-3.0-or-later
-- fig7.lua — Fig. 7 of Barrat & Trizac (2003): the time-averaged local
-- packing fraction of the light grains (species 2), eta_2(x, y), for
-- N = 400 (below the transition) and N = 900 (above), m1 = 3 m2.
--
--   demon scenarios/paper/fig7.lua [quick|smoke] [OUTDIR] [nx=20] [ny=20] [seed=1]
--         [warm=C] [length=C]
--
-- Each run: `warm` collisions per particle, then `length` more with a
-- snapshot every one.  Above the transition the run is averaged with the
-- dense compartment kept on the left (each configuration mirrored when
-- needed, decided with hysteresis; see demon.paper.field_run), below it as
-- it comes.  The heavy species and the temperatures are written too.
--   full : warm 2000, length 3e4: about 1 min of one core.
--   quick: warm 1000, length 3000: about 10 s.    smoke: N = 40, 90.
-- Writes fig7_N=400.dat, fig7_N=900.dat (blocks of constant y: x, y as
-- fractions of the box, then eta and T of each species), fig7.gp, fig7.png.

local paper = require "demon.paper"
local measure = require "demon.measure"
local t0 = paper.clock()
local opt = paper.field_options(arg, {
  about = "Fig. 7 of Barrat & Trizac (2003): the light grains' time-averaged packing fraction for N = 400 and 900.",
  modes = { full = "about 1 min of one core", quick = "about 10 s", smoke = "a second" },
})
local Ns = opt.mode == "smoke" and { 40, 90 } or { 400, 900 }
local files, info_of = {}, {}
print(string.format("# Fig. 7 (%s): m1/m2 = %g, fields on %d x %d bins", opt.mode, opt.ratio, opt.nx, opt.ny))
for _, N in ipairs(Ns) do
  local sys = paper.field_system(opt, N)
  local sim, acc, g, info = paper.field_run(sys)
  info_of[N] = info
  local file = string.format("fig7_N=%d.dat", N)
  files[#files + 1] = file
  measure.write_grid(opt.out .. "/" .. file, g, {
    { "eta_light", g.light.packing }, { "eta_heavy", g.heavy.packing }, { "eta", g.all.packing },
    { "T_light", g.light.T }, { "T_heavy", g.heavy.T } }, {
    title = string.format("Fig. 7: time-averaged fields, N = %d, m1/m2 = %g (%s)", N, opt.ratio,
                          info.aligned and "dense compartment kept on the left" or "not mirrored"),
    params = paper.field_params(sys, g, info) })
  -- the light grains' packing left and right
  local l, r = 0, 0
  for k = 1, g.nx * g.ny do
    local ix = (k - 1) % g.nx
    if ix < g.nx // 2 then l = l + g.light.packing[k] else r = r + g.light.packing[k] end
  end
  local half = g.nx * g.ny / 2
  print(string.format("# N = %4d: <eta_2> left %.5f, right %.5f (eps* at warm-up %.3f, %s, %d flips)",
                      N, l / half, r / half, info.star, info.aligned and "aligned" or "not aligned", info.flips))
  acc:close()
  sim:close()
end
local panels = {}
for i, N in ipairs(Ns) do
  panels[#panels + 1] = string.format([[
set title "N = %d%s"
plot '%s' u 1:2:3 w image notitle
]], N, info_of[N].aligned and " (dense side on the left)" or "", files[i])
end
local fig = paper.figure(opt)
fig:draw("fig7.gp", fig:head("fig7.png", 1200, 520) .. string.format([[
set multiplot layout 1,2 title "%s"
set size ratio 1; set xlabel "x/S"; set ylabel "y/L"
set palette rgbformulae 33,13,10; set cblabel "η_2"
set xrange [0:1]; set yrange [0:1]
set arrow 1 from 0.5, 0.4 to 0.5, 1 nohead lw 3 lc rgb 'white' front
]], fig:title(string.format("Fig. 7 (demon, %s): packing fraction η_2(x, y) of the light grains, m_1 = %g m_2",
                            opt.mode, opt.ratio), string.format("light grains' packing fraction η_2, m_1 = %g m_2", opt.ratio)))
  .. table.concat(panels) .. "unset multiplot\n")
files[#files + 1] = fig:name("fig7.gp")
files[#files + 1] = fig:name("fig7.png")
paper.finish(opt, t0, files)
