-- SPDX-License-Identifier: GPL-3.0-or-later
-- fig8.lua — Fig. 8 of Barrat & Trizac (2003): the components P_xx and
-- P_yy of the pressure tensor given by the equation of state (eq. eos,
-- chi_ij = 1) from the measured partial densities and temperatures
-- T_ix, T_iy, for N = 600 (below the transition) and N = 900 (above),
-- m1/m2 = 3, alpha_ij = 0.9.  Beyond the paper, the same components
-- measured directly (kinetic part plus the collisional transfer along the
-- lines of centres, on the same bins), the equation of state with
-- Henderson's contact value, the ideal part alone, and the divergence
-- (dPxx/dx + dPyy/dy, the paper's hydrostatic check, and the two true
-- components of div P) of each.
--
--   demon scenarios/paper/fig8.lua [quick|smoke] [OUTDIR] [nx=20] [ny=20] [seed=1]
--         [warm=C] [length=C]
--
--   full : warm 2000, length 3e4 collisions per particle: about 1.5 min of one core.
--   quick: warm 1000, length 3000: about 12 s.    smoke: N = 60, 90.
-- Writes fig8_N=600.dat, fig8_N=900.dat (maps), fig8_profiles.dat (x-averages
-- of each compartment), fig8_divergence.dat (bulk rms of the divergences),
-- fig8.gp, fig8.png (the paper's four panels), fig8b.gp, fig8b.png (the
-- comparison with the measured tensor).

local paper = require "demon.paper"
local measure = require "demon.measure"
local columns = require "demon.columns"
local t0 = paper.clock()
local opt = paper.field_options(arg, {
  about = "Fig. 8 of Barrat & Trizac (2003): the pressure tensor from the equation of state and measured, for N = 600 and 900.",
  modes = { full = "about 1.5 min of one core", quick = "about 12 s", smoke = "a second" },
})
local Ns = opt.mode == "smoke" and { 60, 90 } or { 600, 900 }
local wall = { x = 0.5, from = paper.defaults.y0, to = 1 }
local files, info_of = {}, {}
local prof = columns.open(opt.out .. "/fig8_profiles.dat", {
  title = "Fig. 8 (beyond): x-averages of each compartment (left: 0 < x < S/2, right), one block per N\n" ..
          "eos = eq. eos with chi = 1 (the paper), hend = with Henderson's chi, ideal = sum rho_i T_i, meas = measured",
  params = paper.common_params { { "mass_ratio", opt.ratio }, { "nx", opt.nx }, { "ny", opt.ny } },
  names = { "N", "y", "xx_eos_l", "xx_eos_r", "yy_eos_l", "yy_eos_r", "xx_hend_l", "xx_hend_r", "yy_hend_l",
            "yy_hend_r", "xx_ideal_l", "xx_ideal_r", "yy_ideal_l", "yy_ideal_r", "xx_meas_l", "xx_meas_r",
            "yy_meas_l", "yy_meas_r" } })
local divrows, balance = {}, {}
print(string.format("# Fig. 8 (%s): m1/m2 = %g, pressure on %d x %d bins (units m2 v0^2 / sigma^2)", opt.mode,
                    opt.ratio, opt.nx, opt.ny))
for _, N in ipairs(Ns) do
  local sys = paper.field_system(opt, N)
  local sim, acc, g, info = paper.field_run(sys)
  info_of[N] = info
  local eos = measure.eos(g)
  local hend = measure.eos(g, { chi = "henderson" })
  local meas = measure.pressure(g)
  local ideal = { xx = eos.ideal_xx, yy = eos.ideal_yy }
  local div = {
    eos = measure.divergence(g, eos, { wall = wall }),
    ideal = measure.divergence(g, ideal, { wall = wall }),
    meas = measure.divergence(g, meas, { wall = wall }),
  }
  local file = string.format("fig8_N=%d.dat", N)
  files[#files + 1] = file
  measure.write_grid(opt.out .. "/" .. file, g, {
    { "Pxx_eos", eos.xx }, { "Pyy_eos", eos.yy }, { "Pxx_hend", hend.xx }, { "Pyy_hend", hend.yy },
    { "Pxx_ideal", eos.ideal_xx }, { "Pyy_ideal", eos.ideal_yy },
    { "Pxx_meas", meas.xx }, { "Pyy_meas", meas.yy }, { "Pxy_meas", meas.xy },
    { "div_eos", div.eos.paper }, { "div_ideal", div.ideal.paper }, { "div_meas", div.meas.paper },
    { "divx_meas", div.meas.x }, { "divy_meas", div.meas.y } }, {
    title = string.format("Fig. 8: pressure tensor, N = %d, m1/m2 = %g (%s)", N, opt.ratio,
                          info.aligned and "dense compartment kept on the left" or "not mirrored"),
    params = paper.field_params(sys, g, info) })
  -- x-averages in each compartment
  local half = g.nx // 2
  for iy = 0, g.ny - 1 do
    local row = { N, (iy + 0.5) / g.ny }
    for _, P in ipairs { { eos.xx, eos.yy }, { hend.xx, hend.yy }, { eos.ideal_xx, eos.ideal_yy },
                         { meas.xx, meas.yy } } do
      for _, comp in ipairs(P) do
        local l, r = 0, 0
        for ix = 0, g.nx - 1 do
          local v = comp[iy * g.nx + ix + 1]
          if ix < half then l = l + v / half else r = r + v / half end
        end
        row[#row + 1] = l
        row[#row + 1] = r
      end
    end
    prof:row(row)
  end
  prof:blank(); prof:blank()
  -- the bulk rms of each divergence (away from the floor, ceiling and
  -- side walls: bins 2..n-1), against the rms of its two terms
  local function rms(list)
    local s, n = 0, 0
    for iy = 1, g.ny - 2 do
      for ix = 1, g.nx - 2 do
        local v = list[iy * g.nx + ix + 1]
        s, n = s + v * v, n + 1
      end
    end
    return n > 0 and math.sqrt(s / n) or 0
  end
  -- the hydrostatic balance without derivatives: above y0 each
  -- compartment's x-averaged P_yy(y) must be flat (the separator and the
  -- side walls take no y-momentum), below y0 the whole width's; P_xx must
  -- agree on both sides below y0.  Interior rows only (the first and last
  -- bins contain the layer that centres cannot reach).
  for _, which in ipairs { { "eos", eos }, { "ideal", ideal }, { "meas", meas } } do
    local P = which[2]
    local function strip(comp, iy, ix0, ix1)
      local sum = 0
      for ix = ix0, ix1 do sum = sum + comp[iy * g.nx + ix + 1] end
      return sum / (ix1 - ix0 + 1)
    end
    local regions = { { "left_above", 0, half - 1, true }, { "right_above", half, g.nx - 1, true },
                      { "below", 0, g.nx - 1, false } }
    for _, reg in ipairs(regions) do
      local vals = {}
      for iy = 1, g.ny - 2 do
        local y = (iy + 0.5) / g.ny
        if (y > wall.from) == reg[4] then vals[#vals + 1] = strip(P.yy, iy, reg[2], reg[3]) end
      end
      local m, e = paper.mean_err(vals)
      local sd = e * math.sqrt(#vals)
      local jump = 0 / 0
      if not reg[4] then              -- P_xx left vs right below y0
        local l, r = {}, {}
        for iy = 1, g.ny - 2 do
          if (iy + 0.5) / g.ny <= wall.from then
            l[#l + 1] = strip(P.xx, iy, 0, half - 1)
            r[#r + 1] = strip(P.xx, iy, half, g.nx - 1)
          end
        end
        jump = (paper.mean_err(l) - paper.mean_err(r)) / paper.mean_err(l)
      end
      balance[#balance + 1] = { N, which[1], reg[1], m, sd / m, jump }
    end
  end
  for _, which in ipairs { "eos", "ideal", "meas" } do
    local d = div[which]
    divrows[#divrows + 1] = { N, which, rms(d.paper), rms(d.dxx_dx), rms(d.dyy_dy), rms(d.x), rms(d.y) }
  end
  print(string.format("# N = %d (%s): bulk rms of dPxx/dx + dPyy/dy, and of dPxx/dx, dPyy/dy:", N,
                      info.aligned and "dense side on the left" or "symmetric, not mirrored"))
  for k = #divrows - 2, #divrows do
    local r = divrows[k]
    print(string.format("#   %-6s %.3e   (%.3e, %.3e)", r[2], r[3], r[4], r[5]))
  end
  acc:close()
  sim:close()
end
prof:close()
paper.write(opt.out .. "/fig8_divergence.dat", {
  title = "Fig. 8 (beyond): bulk rms of the divergence of each pressure tensor\n" ..
          "paper = dPxx/dx + dPyy/dy; divx = dPxx/dx + dPxy/dy, divy = dPxy/dx + dPyy/dy (0 for the eos, which has no Pxy)",
  params = paper.common_params { { "mass_ratio", opt.ratio }, { "nx", opt.nx }, { "ny", opt.ny } },
  names = { "N", "tensor", "rms_paper", "rms_dxx_dx", "rms_dyy_dy", "rms_divx", "rms_divy" }, rows = divrows })

paper.write(opt.out .. "/fig8_balance.dat", {
  title = "Fig. 8 (beyond): hydrostatic balance without derivatives, interior rows\n" ..
          "Pyy = mean of the x-averaged P_yy(y) over the rows of the region, rel_sd = its spread over the rows / mean " ..
          "(0 when the balance holds); xx_jump = (P_xx left - right)/left below y0 (0 when it holds)\n" ..
          "nan: not this row's quantity (xx_jump is given on the rows below y0 only)",
  params = paper.common_params { { "mass_ratio", opt.ratio }, { "nx", opt.nx }, { "ny", opt.ny } },
  names = { "N", "tensor", "region", "Pyy", "rel_sd", "xx_jump" }, rows = balance })
print("#     N tensor region        P_yy     rel. spread  P_xx jump below y0")
for _, b in ipairs(balance) do
  print(string.format("# %5d %-6s %-12s %.5f  %9.4f  %s", b[1], b[2], b[3], b[4], b[5],
                      b[6] == b[6] and string.format("%+.4f", b[6]) or ""))
end

local fig = paper.figure(opt)
local head = [[
set size ratio 1; set xlabel "x/S"; set ylabel "y/L"
set palette rgbformulae 22,13,-31; set xrange [0:1]; set yrange [0:1]
set arrow 1 from 0.5, 0.4 to 0.5, 1 nohead lw 3 lc rgb 'white' front
]]
local unit = "(m_2 v_0^2/σ^2)"
local p4 = {}
for i, N in ipairs(Ns) do
  p4[#p4 + 1] = string.format([[
set title "%s, N = %d"; set cblabel "P_{xx} %s"
plot '%s' u 1:2:3 w image notitle
set title "%s, N = %d"; set cblabel "P_{yy} %s"
plot '%s' u 1:2:4 w image notitle
]], fig:title("P_{xx} (eq. eos, χ = 1)", "P_{xx}"), N, unit, files[i],
    fig:title("P_{yy} (eq. eos, χ = 1)", "P_{yy}"), N, unit, files[i])
end
fig:draw("fig8.gp", fig:head("fig8.png", 1100, 1000) .. string.format([[
set multiplot layout 2,2 title "%s"
]], fig:title(string.format("Fig. 8 (demon, %s): pressure tensor from the equation of state, m_1/m_2 = %g, α = 0.9%s",
                            opt.mode, opt.ratio, info_of[Ns[2]].aligned and
                            string.format("; N = %d: dense side on the left", Ns[2]) or ""),
              string.format("pressure from the equation of state, m_1/m_2 = %g", opt.ratio))) .. head ..
  table.concat(p4) .. "unset multiplot\n")
local N2 = Ns[2]
local function profiles(block, xx_or_yy, ideal)   -- eos, measured (and ideal) left and right
  local eos, meas, id = table.unpack(xx_or_yy)
  local list = string.format("'fig8_profiles.dat' index %d u 2:%d w lp pt 7 ps 0.5 t 'eos χ = 1, left', " ..
                             "'' index %d u 2:%d w lp pt 6 ps 0.5 t 'eos χ = 1, right', \\\n" ..
                             "     '' index %d u 2:%d w l lw 2 t 'measured, left', '' index %d u 2:%d w l lw 2 t 'measured, right'",
                             block, eos, block, eos + 1, block, meas, block, meas + 1)
  if ideal then
    list = list .. string.format(", \\\n     '' index %d u 2:%d w l dt 2 t 'ideal, left', '' index %d u 2:%d w l dt 2 t 'ideal, right'",
                                 block, id, block, id + 1)
  end
  return list
end
fig:draw("fig8b.gp", fig:head("fig8b.png", 1500, 1000) .. string.format([[
set multiplot layout 2,3 title "%s"
]], fig:title(string.format("Fig. 8, beyond the paper (demon, %s): N = %d, m_1/m_2 = %g: measured tensor, equation of state, divergence",
                            opt.mode, N2, opt.ratio), string.format("measured pressure, N = %d, m_1/m_2 = %g", N2, opt.ratio)))
  .. head .. string.format([[
set title "%s"; set cblabel "P_{xx} %s"
plot '%s' u 1:2:9 w image notitle
set title "P_{yy} measured"; set cblabel "P_{yy} %s"
plot '%s' u 1:2:10 w image notitle
set title "%s"; set cblabel "%s"
plot '%s' u 1:2:12 w image notitle
unset arrow 1; set size noratio; set autoscale; set xtics 0.2; set key top right font ",8"
set offsets 0, 0, graph 0.6, 0            # room for the key above the curves
set title "%s"; set xlabel "y/L"; set ylabel "P_{xx} %s"
plot %s
set title "%s"; set ylabel "P_{yy} %s"
plot %s
set title "P_{yy}(y), N = %d"
plot %s
unset multiplot
]], fig:title("P_{xx} measured (kinetic + collisional)", "P_{xx} measured"), unit, files[2], unit, files[2],
    fig:title("∂_x P_{xx} + ∂_y P_{yy} (eq. eos, χ = 1)", "∂_xP_{xx} + ∂_yP_{yy} (eos)"),
    fig:title("∂_xP_{xx} + ∂_yP_{yy} (m_2 v_0^2/σ^3)", "m_2 v_0^2/σ^3"), files[2],
    fig:title("P_{xx}(y), x-averaged in each compartment", "P_{xx}(y)"), unit, profiles(1, { 3, 15, 11 }, true),
    fig:title("P_{yy}(y), x-averaged in each compartment", "P_{yy}(y)"), unit, profiles(1, { 5, 17, 13 }, true),
    Ns[1], profiles(0, { 5, 17 }, false)))
for _, f in ipairs { "fig8_profiles.dat", "fig8_divergence.dat", "fig8_balance.dat", fig:name("fig8.gp"), fig:name("fig8.png"),
                     fig:name("fig8b.gp"), fig:name("fig8b.png") } do
  files[#files + 1] = f
end
paper.finish(opt, t0, files)
