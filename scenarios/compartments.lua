-- SPDX-License-Identifier: GPL-3.0-or-later
-- van der Weele's granular clustering in k compartments under gravity, and
-- its hysteresis (van der Weele, van der Meer, Versluis & Lohse, Europhys.
-- Lett. 53, 328 (2001); van der Meer et al., PRL 88, 174302 (2002)).
--
-- Five compartments in a row (or, with `ring`, in a ring through periodic
-- sides), each wall with the same small window near the floor, shaken by a
-- saw-tooth floor.  All the grains start in the middle compartment at weak
-- shaking; the floor speed v0 is raised in steps to strong shaking, where
-- the grains spread evenly, then lowered again in the same steps.  For k >= 3
-- the flux model predicts a first-order, hysteretic transition: the uniform
-- state stays stable down to B = k^2 (B = a N^2 of Eggers' F = A n^2
-- exp(-a n^2)), while a cluster, once there, survives up to a much weaker
-- B; in between both are stable and the state depends on the history.
--
-- The model needs B(v0).  It is measured first, on two of these same
-- compartments side by side holding the same N grains (Eggers' system,
-- scenarios/eggers.lua): their flux function fitted in Eggers' form at two
-- floor speeds where they cluster gives B1 in B(v0) = B1 / v0^2 (Eggers'
-- scaling: the temperature goes as v0^2, the scale height with it; the
-- eggers scenario finds B v0^2 constant to 5% for 1.2 <= v0 <= 1.45).
-- Van der Weele's equations are then followed through the same up-and-down
-- protocol, and the floor speeds where they spread the cluster and form it
-- again are set beside the measured ones.  Each uniform stage also gives
-- the local slope d ln F / d ln n at N/k, whose sign is the model's
-- stability criterion.
--
--   demon scenarios/compartments.lua [quick|smoke] [ring] [seed=N] [OUTDIR]   (default out/compartments)
--
-- Writes compartments_calibration.dat (B at the two floor speeds),
-- compartments_stages.dat (one line per stage: v0, the fraction in the
-- fullest compartment, the local slope), compartments_series.dat (the
-- populations in time), compartments_model.dat (van der Weele's model along
-- the same protocol), compartments.gp and, with gnuplot, compartments.png.
-- Units: sigma = m = g = 1.  See docs/gravity.md.

local walls = require "demon.gravity_walls"
local flux = require "demon.gravity_flux"
local report = require "demon.gravity_report"
local columns = require "demon.columns"

local opt = report.options(arg, "compartments", {
  about = "van der Weele's clustering in five compartments under gravity, its hysteresis, and the flux model's prediction of both.",
  modes = { full = "about 2 min of one core", quick = "under a minute", smoke = "a few seconds (for the tests)" },
  words = { ring = "the compartments in a ring (periodic sides) rather than a row" },
})

local k = 5                        -- compartments
local N = 100                      -- grains: 20 a compartment when uniform
local alpha = 0.7
local cw, height = 50, 200         -- each compartment 50 x 200, ceiling elastic
local window_at, window_width = 20, 4
local tc = 1e-4
local step = opt.smoke and 0.6 or opt.quick and 0.2 or 0.1
local v_low, v_high = 0.4, 1.6
local stage_time = opt.smoke and 600 or opt.quick and 3000 or 20000
local every, series_every = 5, 50
local calib_v = { 1.3, 1.4 }       -- where two compartments cluster: F sampled at both ends
local calib_time = opt.smoke and 1500 or opt.quick and 10000 or 40000

local up, protocol = {}, {}
for i = 0, math.floor((v_high - v_low) / step + 0.5) do up[#up + 1] = v_low + i * step end
for _, v in ipairs(up) do protocol[#protocol + 1] = { v0 = v, dir = 1 } end
for i = #up - 1, 1, -1 do protocol[#protocol + 1] = { v0 = up[i], dir = -1 } end

report.folder(opt.outdir)
local params = {
  { "scenario", "compartments" }, { "k", k }, { "layout", opt.ring and "ring" or "row" },
  { "N", N }, { "alpha", alpha }, { "gravity", 1 }, { "compartment_width", cw },
  { "height", height }, { "window_at", window_at }, { "window_width", window_width },
  { "tc", tc }, { "v0_low", v_low }, { "v0_high", v_high }, { "v0_step", step },
  { "stage_time", stage_time }, { "start", "all grains in compartment 3" },
  { "calibration_v0", calib_v }, { "calibration_time", calib_time }, { "calibration_exponent", 2 },
  { "seed", opt.seed }, { "mode", opt.smoke and "smoke" or opt.quick and "quick" or "full" },
  { "demon", demon.version },
}

print(string.format("# van der Weele: k = %d (%s), N = %d, alpha = %g, compartments %g x %g, window %g..%g, %s, seed %d, demon %s",
  k, opt.ring and "ring" or "row", N, alpha, cw, height, window_at, window_at + window_width,
  opt.smoke and "smoke" or opt.quick and "quick" or "full", opt.seed, demon.version))
local t_start = os.clock()

-- ** Calibration: B(v0) from two compartments ***********************************

local calib = {}
for i, v0 in ipairs(calib_v) do
  local two <close> = demon.new{
    species = { { name = "grain", count = N } },
    width = 2 * cw, height = height, restitution = alpha, gravity = 1, temperature = v0 ^ 2,
    walls = { bottom = { sawtooth = v0 } },
    separators = walls.window{ x = 0.5, at = window_at, width = window_width, height = height },
    seed = opt.seed * 1000 + 900 + i, tc = tc, flux = true,
  }
  local tally = flux.tally(two)
  local g2 = flux.guard(two, { temperature = v0 ^ 2, tally = tally })
  two:run{ time = calib_time, every = every, call = function() g2:check() end }
  tally:collect()
  local time, out = tally:pooled()
  local fit = flux.fit(time, out, { N = N, p = 2, nmin = 2 })
  calib[i] = { v0, fit and fit.B or 0 / 0, fit and fit.B_err or 0 / 0 }
  print(string.format("# calibration, two compartments at v0 = %.2f: B = %.2f +- %.2f", v0, calib[i][2], calib[i][3]))
end
-- B v0^2, weighted mean of the two (and, as a check, the exponent through
-- the two points)
local beta, sw, swb = 2, 0, 0
for _, c in ipairs(calib) do
  if c[2] == c[2] and c[3] > 0 then
    local w = 1 / (c[3] * c[1] ^ 2) ^ 2
    sw, swb = sw + w, swb + w * c[2] * c[1] ^ 2
  end
end
local B1 = sw > 0 and swb / sw or 0 / 0
local through = math.log(calib[1][2] / calib[2][2]) / math.log(calib_v[2] / calib_v[1])
print(string.format("# B(v0) = %.3g / v0^2 (the exponent through the two points: %.2f): uniform unstable at B = k^2 = %d,"
  .. " v0 = %.3f", B1, through, k * k, math.sqrt(B1 / (k * k))))

-- ** The protocol ******************************************************************

local sim = demon.new{
  species = { { name = "grain", count = 0 } },
  width = k * cw, height = height, restitution = alpha, gravity = 1, temperature = v_low ^ 2,
  walls = { bottom = { sawtooth = v_low },
            left = opt.ring and "periodic" or "elastic", right = opt.ring and "periodic" or "elastic" },
  separators = walls.row{ k = k, at = window_at, width = window_width, height = height, ring = opt.ring },
  seed = opt.seed, tc = tc, flux = true,
}
assert(#sim:counts() == k, "the walls should make k compartments")
sim:add{ count = N, compartment = (k + 1) // 2, temperature = v_low ^ 2 }
local guard = flux.guard(sim, { temperature = v_low ^ 2 })

local names = { "time", "v0" }
for j = 1, k do names[#names + 1] = "n" .. j end
local series = columns.open(opt.outdir .. "/compartments_series.dat", {
  title = "populations of the compartments in time, through the whole protocol", params = params,
  names = names,
})

print("# stage dir    v0  max_fraction    sd   slope +-err   populations (end)     kicks  cpu_s")

local e0 = sim:energy() + sim:potential_energy()
local tot0 = sim:totals()
local stages = {}
for i, st in ipairs(protocol) do
  local c0 = os.clock()
  sim:set{ walls = { bottom = { sawtooth = st.v0 } } }   -- restarts the engine's flux tallies
  guard.temperature = st.v0 ^ 2
  local tally = flux.tally(sim)
  guard.tally = tally
  local kicks0 = guard.kicks
  local t_stage, sum, sum2, cnt, next_series = sim:time(), 0, 0, 0, sim:time()
  sim:run{ time = stage_time, every = every, call = function(s)
    guard:check()
    local c = s:counts()
    if s:time() >= next_series - 1e-9 then
      local row = { s:time(), st.v0 }
      for j = 1, k do row[#row + 1] = c[j].total end
      series:row(row)
      next_series = next_series + series_every
    end
    if s:time() - t_stage > 0.5 * stage_time then     -- the second half of the stage
      local mx = 0
      for j = 1, k do mx = math.max(mx, c[j].total) end
      sum, sum2, cnt = sum + mx / N, sum2 + (mx / N) ^ 2, cnt + 1
    end
  end }
  tally:collect()
  local mean = sum / cnt
  local sd = math.sqrt(math.max(0, sum2 / cnt - mean * mean))
  -- In a uniform stage every compartment holds about n_u = N/k: the local
  -- slope s = d ln F / d ln n there decides the uniform state's stability
  -- (unstable when F falls with n, s < 0; in Eggers' form s = 2 - 2 B / k^2).
  local s_slope, s_err = 0 / 0, 0 / 0
  if mean < 0.5 then
    local time, out = tally:pooled()
    local fit = flux.fit(time, out, { a = 0, nmin = 2 })
    if fit then s_slope, s_err = fit.p, fit.p_err end
  end
  local c = sim:counts()
  local pops = {}
  for j = 1, k do pops[j] = c[j].total end
  local fullest = 0
  for j = 1, k do fullest = math.max(fullest, pops[j] / N) end
  stages[i] = { i, st.dir, st.v0, mean, sd, fullest, s_slope, s_err,
                guard.kicks - kicks0, sim:collisions(), os.clock() - c0, table.unpack(pops) }
  -- "-" where a stage has no slope (not uniform): never "nan" in the table
  local function cell(fmt, v) return v == v and string.format(fmt, v) or "-" end
  print(string.format("%6d %+3d %6.2f %10.3f %8.3f %7s %5s   %-20s %6d %6.1f", i, st.dir, st.v0,
    mean, sd, cell("%.2f", s_slope), cell("%.2f", s_err), table.concat(pops, " "), guard.kicks - kicks0, os.clock() - c0))
end
series:close()

local tot = sim:totals()
local residual = (sim:energy() + sim:potential_energy() - e0)
  - (tot.energy_in - tot0.energy_in - (tot.energy_lost - tot0.energy_lost) + guard.energy)
local stage_names = { "stage", "dir", "v0", "max_fraction", "sd", "end_max_fraction", "slope", "slope_err",
                      "kicks", "collisions", "cpu_s" }
for j = 1, k do stage_names[#stage_names + 1] = "end_n" .. j end
columns.write(opt.outdir .. "/compartments_stages.dat", {
  title = "one line per stage: dir +1 shaking raised, -1 lowered; max_fraction: mean over the second half\n"
    .. "of the stage of the fraction in the fullest compartment (sd its spread in time), end_max_fraction\n"
    .. "the same at the stage's end; uniform stages only: slope = d ln F / d ln n of the flux near N/k\n"
    .. "(all compartments pooled, n >= 2): the uniform state is stable in the flux model when it is > 0\n"
    .. "nan: no slope (a stage that is not uniform, or whose flux could not be fitted)",
  params = params, names = stage_names, rows = stages,
})

-- ** The flux model along the same protocol ************************************
-- Van der Weele's equations with the calibrated B(v0), followed through the
-- same up-and-down protocol from the cluster, on a finer grid of v0.

local mrows, v_cluster, v_spread = {}, nil, nil
if beta == beta and B1 == B1 then             -- (a failed calibration: no model)
  local fine_v, fine_B = {}, {}
  local nfine = 60
  for i = 0, nfine do fine_v[#fine_v + 1] = v_low + (v_high - v_low) * i / nfine end
  for i = nfine - 1, 0, -1 do fine_v[#fine_v + 1] = v_low + (v_high - v_low) * i / nfine end
  for i, v in ipairs(fine_v) do fine_B[i] = B1 * v ^ -beta end
  local model = flux.hysteresis{ k = k, B = fine_B, p = 2, ring = opt.ring, start = "cluster" }
  for i, r in ipairs(model) do
    local dir = i <= nfine + 1 and 1 or -1
    mrows[i] = { dir, fine_v[i], r.B, r.max }
    if dir == 1 and not v_spread and r.max < 0.5 then v_spread = fine_v[i] end
    if dir == -1 and r.max > 0.5 and not v_cluster then v_cluster = fine_v[i] end
  end
end
columns.write(opt.outdir .. "/compartments_model.dat", {
  title = string.format("van der Weele's model, F(x) = x^2 exp(-B x^2), B(v0) = %.4g / v0^%g from two compartments", B1, beta),
  params = params, names = { "dir", "v0", "B", "max_fraction" }, rows = mrows,
})
columns.write(opt.outdir .. "/compartments_calibration.dat", {
  title = "Eggers' B = a N^2 fitted to the flux of two of these compartments holding the N grains",
  params = params, names = { "v0", "B", "B_err" }, rows = calib,
})

-- The measured thresholds: the first stage up that ends spread out, the
-- first stage down that ends clustered.
local m_spread, m_cluster
for _, s in ipairs(stages) do
  if s[2] == 1 and not m_spread and s[6] < 0.5 then m_spread = s[3] end
  if s[2] == -1 and not m_cluster and s[6] > 0.5 then m_cluster = s[3] end
end
local function show(v) return v and string.format("%.2f", v) or "none" end
print(string.format("# cluster spreads out (shaking raised): measured at v0 = %s, model %s", show(m_spread), show(v_spread)))
print(string.format("# cluster forms again (shaking lowered): measured at v0 = %s, model %s", show(m_cluster), show(v_cluster)))
print(string.format("# lone runaways re-drawn: %d; energy balance residual %.2e (relative)", guard.kicks,
  residual / (e0 + tot.energy_in - tot0.energy_in)))

-- ** Figure ******************************************************************

local curves = {}
for j = 1, k do
  curves[#curves + 1] = string.format("'compartments_series.dat' u ($1/1000):($%d/%d) w l lw 1.5 t 'compartment %d'", j + 2, N, j)
end
local script = table.concat({
  "# van der Weele's hysteresis: gnuplot compartments.gp (from this folder)",
  "set terminal pngcairo size 1200,520 font ',11'",
  "set output 'compartments.png'",
  "set multiplot layout 1,2",
  string.format("set title 'Fraction in the fullest of %d compartments (%s), shaking raised then lowered'", k, opt.ring and "ring" or "row"),
  "set xlabel 'floor speed v_0  (shaking strength v_0^2/g{/Symbol s} = v_0^2)'",
  "set ylabel 'fraction in the fullest compartment'",
  string.format("set yrange [0:1.05]"), "set key center right",
  string.format("plot %g w l dt 3 lc 'gray' t 'uniform 1/k', \\", 1 / k),
  "  'compartments_model.dat' u ($1 > 0 ? $2 : 1/0):4 w l lw 2 lc 'red' t 'model, raised', \\",
  "  '' u ($1 < 0 ? $2 : 1/0):4 w l lw 2 dt 2 lc 'blue' t 'model, lowered', \\",
  "  'compartments_stages.dat' u ($2 > 0 ? $3 : 1/0):4:5 w yerrorbars pt 7 ps 1.2 lc 'red' t 'measured, raised', \\",
  "  '' u ($2 < 0 ? $3 : 1/0):4:5 w yerrorbars pt 6 ps 1.6 lw 2 lc 'blue' t 'measured, lowered'",
  "set title 'Populations in time (the shaking steps up, then down)'",
  "set xlabel 'time / 1000'", "set ylabel 'fraction of the grains'", "set y2label 'v_0'",
  "set y2tics", "set ytics nomirror", "set key outside bottom center horizontal",
  "plot " .. table.concat(curves, ", ") .. ", \\",
  "  'compartments_series.dat' u ($1/1000):2 axes x1y2 w steps lw 2 lc 'black' t 'v_0 (right axis)'",
  "unset multiplot",
}, "\n") .. "\n"
local drawn = report.figure(opt.outdir, "compartments.gp", script)
print(string.format("# %s: compartments_stages.dat compartments_series.dat compartments_model.dat compartments.gp%s; %.1f s",
  opt.outdir, drawn and " compartments.png" or "", os.clock() - t_start))
