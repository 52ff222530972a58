-- SPDX-License-Identifier: GPL-3.0-or-later
-- Eggers' granular Maxwell demon: two compartments under gravity, shaken
-- by a saw-tooth floor, joined by a small window near the floor (Eggers,
-- PRL 83, 5322 (1999); the experiment of Schlichting & Nordmeier).
--
-- Eggers' flux model: particles leave a compartment holding n of them at
-- the rate F(n) = A n^2 exp(-a n^2) — n times the density at the window,
-- n / lambda exp(-h / lambda), times the speed sqrt(T), with a scale height
-- lambda = T/(m g) that falls as 1/n^2 because a fuller compartment
-- dissipates more of what the floor gives.  With B = a N^2 the flux
-- balance F(n) = F(N - n) has the symmetric state as its only stable
-- point for B < 4; at B = 4 a pitchfork gives two asymmetric ones.
--
-- Here, for each floor speed v0, the engine tallies exactly how long the
-- compartments hold n particles and how many leave while they do; F(n) is
-- fitted in Eggers' form (ln(F/n^2) linear in n^2, weighted by counts), the
-- fit's B gives the fixed points the model predicts, and these are set
-- beside the measured distribution of eps = (N - 2 N_left)/(2 N).
--
--   demon scenarios/eggers.lua [quick|smoke] [seed=N] [OUTDIR]     (default out/eggers)
--
-- Writes eggers_flux.dat (F(n) and the fits), eggers_pdf.dat (the pdf of
-- eps), eggers_fits.dat (one line per v0: B, predicted and measured
-- asymmetry), eggers_pitchfork.dat (the model's bifurcation), eggers.gp and,
-- with gnuplot, eggers_flux.png and eggers_bifurcation.png.
-- Units: sigma = m = g = 1.  See docs/gravity.md.

local walls = require "demon.gravity_walls"
local flux = require "demon.gravity_flux"
local report = require "demon.gravity_report"
local columns = require "demon.columns"

local opt = report.options(arg, "eggers", {
  about = "Eggers' granular Maxwell demon under gravity: the flux function F(n) measured, Eggers' form fitted, its pitchfork beside the measured asymmetry.",
  modes = { full = "12 floor speeds: about 2 min of one core", quick = "4 floor speeds: under a minute",
            smoke = "a few seconds (for the tests)" },
})

local N = 100                 -- grains in all
local alpha = 0.7             -- restitution, every pair
local width, height = 100, 200  -- two compartments 50 x 200; the ceiling elastic
local window_at, window_width = 20, 4  -- centres pass for 20.5 < y < 23.5
local tc = 1e-4               -- TC model against collapse in the dense cluster
local v0s = opt.smoke and { 1.3, 2.0 } or opt.quick and { 1.3, 1.5, 1.7, 2.0 }
  or { 1.2, 1.3, 1.4, 1.45, 1.5, 1.55, 1.6, 1.65, 1.7, 1.8, 2.0, 2.2 }
local run_time = opt.smoke and 1500 or opt.quick and 6000 or 40000   -- each of the two runs per v0
local skip = 0.2 * run_time                     -- transient, left out of the pdf
local every = 5                                 -- guard and field samples

report.folder(opt.outdir)
local params = {
  { "scenario", "eggers" }, { "N", N }, { "alpha", alpha }, { "gravity", 1 },
  { "width", width }, { "height", height }, { "window_at", window_at },
  { "window_width", window_width }, { "tc", tc }, { "run_time", run_time },
  { "skip", skip }, { "runs_per_v0", 2 }, { "seed", opt.seed },
  { "mode", opt.smoke and "smoke" or opt.quick and "quick" or "full" },
  { "demon", demon.version },
}

-- ** One run ****************************************************************
-- start = "left": every grain in compartment 1, so that the relaxation
-- sweeps F(n) over the whole range of n; "mixed": spread over the box, so
-- that the symmetry has to break by itself.

local function copy(t)
  local c = {}
  for i = 1, #t do c[i] = t[i] end
  return c
end

local function one_run(v0, start, seed)
  local sim <close> = demon.new{
    species = { { name = "grain", count = start == "mixed" and N or 0 } },
    width = width, height = height, restitution = alpha, gravity = 1,
    temperature = v0 * v0, walls = { bottom = { sawtooth = v0 } },
    separators = walls.window{ x = 0.5, at = window_at, width = window_width, height = height },
    seed = seed, tc = tc, flux = true,
  }
  if start == "left" then sim:add{ count = N, compartment = 1, temperature = v0 * v0 } end
  local t = flux.tally(sim)
  local guard = flux.guard(sim, { temperature = v0 * v0, tally = t })
  local e0 = sim:energy() + sim:potential_energy()
  local tot0 = sim:totals()
  -- bins 4 high: bin 6 is the window's height, 20 < y < 24
  local fields <close> = sim:fields{ nx = 2, ny = height // 4 }
  sim:run{ time = skip, every = every, call = function() guard:check() end }
  t:collect()
  local before = copy(t.time[1])
  sim:run{ time = run_time - skip, every = every, call = function()
    guard:check()
    fields:sample()
  end }
  t:collect()
  local pdf = {}
  for n = 0, N do pdf[n + 1] = t.time[1][n + 1] - (before[n + 1] or 0) end
  local tot = sim:totals()
  local balance = (sim:energy() + sim:potential_energy() - e0)
    - (tot.energy_in - tot0.energy_in - (tot.energy_lost - tot0.energy_lost) + guard.energy)
  local scale = e0 + tot.energy_in - tot0.energy_in
  local time, out = t:pooled()
  return { time = time, out = out, pdf = pdf, grid = fields:grid(), kicks = guard.kicks,
           collisions = sim:collisions(), balance = balance / scale }
end

-- ** Every v0 ***************************************************************

local flux_file = columns.open(opt.outdir .. "/eggers_flux.dat", {
  title = "Eggers' flux function: F(n) = departures / time at n, both compartments and both runs pooled\n"
    .. "fit2: A n^2 exp(-a n^2) (Eggers); fitp: A n^p exp(-a n^2); one block per v0",
  params = params,
  names = { "v0", "n", "time_at_n", "departures", "F", "F_over_n2", "fit2", "fitp" },
})
local pdf_file = columns.open(opt.outdir .. "/eggers_pdf.dat", {
  title = "distribution of eps = (N - 2 N_left)/(2N): time fractions after the transients, both runs;\n"
    .. "pdf_sym = (pdf(eps) + pdf(-eps))/2; one block per v0",
  params = params,
  names = { "v0", "n_left", "eps", "pdf", "pdf_sym" },
})

local rows = {}
local t_start = os.clock()
print(string.format("# Eggers: N = %d, alpha = %g, box %g x %g, window %g..%g, tc = %g, %s, seed %d, demon %s",
  N, alpha, width, height, window_at, window_at + window_width, tc,
  opt.smoke and "smoke" or opt.quick and "quick" or "full",
  opt.seed, demon.version))
print("#    v0       B  +-err  p_free  +-err  eps_model  eps_peak  <|eps|>  mfp_window  kicks   cpu_s")

for iv, v0 in ipairs(v0s) do
  local c0 = os.clock()
  local a = one_run(v0, "left", opt.seed * 1000 + 2 * iv)
  local b = one_run(v0, "mixed", opt.seed * 1000 + 2 * iv + 1)
  local time, out, pdf = {}, {}, {}
  for i = 1, N + 1 do
    time[i] = (a.time[i] or 0) + (b.time[i] or 0)
    out[i] = (a.out[i] or 0) + (b.out[i] or 0)
    pdf[i] = a.pdf[i] + b.pdf[i]
  end
  -- n = 1 is left out of the fits: a lone grain has no one to collide with,
  -- its energy is set by the guard, not by the flux balance (see the guard).
  local f2 = flux.fit(time, out, { N = N, p = 2, nmin = 2 })
  local fp = flux.fit(time, out, { N = N, nmin = 2 })
  -- the model's stable asymmetry: the largest |eps| of a stable fixed point
  local eps_model = 0
  if f2 then
    for _, r in ipairs(flux.fixed_points(f2.F, N)) do
      if r.stable then eps_model = math.max(eps_model, math.abs(r.eps)) end
    end
  end
  -- the measured pdf, symmetrised (the two compartments are alike)
  local total, sym, mean_abs = 0, {}, 0
  for i = 1, N + 1 do total = total + pdf[i] end
  for n = 0, N do
    sym[n + 1] = 0.5 * (pdf[n + 1] + pdf[N - n + 1]) / total
    mean_abs = mean_abs + math.abs(demon.asymmetry_of(N, n)) * pdf[n + 1] / total
  end
  local mode = report.mode(sym, 1, N // 2 + 1) - 1
  local eps_peak = demon.asymmetry_of(N, mode)
  -- mean free path at the window's height, 1/(2 sqrt 2 rho sigma), in the
  -- denser compartment (the effusion regime wants it well above the window)
  local rho = 0
  for _, g in ipairs{ a.grid, b.grid } do
    for ix = 0, 1 do
      rho = math.max(rho, g.number[5 * g.nx + ix + 1] / ((width / 2) * 4))
    end
  end
  local mfp = rho > 0 and 1 / (2 * math.sqrt(2) * rho) or math.huge
  local kicks = a.kicks + b.kicks
  local cpu = os.clock() - c0
  rows[#rows + 1] = { v0, f2 and f2.B or 0 / 0, f2 and f2.B_err or 0 / 0, fp and fp.p or 0 / 0,
                      fp and fp.p_err or 0 / 0, fp and fp.B or 0 / 0, eps_model, eps_peak, mean_abs, mfp,
                      kicks, a.collisions + b.collisions, math.max(math.abs(a.balance), math.abs(b.balance)), cpu }
  print(string.format("%7.3f %7.2f %6.2f %7.2f %6.2f %10.3f %9.3f %8.3f %11.1f %6d %7.1f",
    v0, rows[#rows][2], rows[#rows][3], rows[#rows][4], rows[#rows][5], eps_model, eps_peak,
    mean_abs, mfp, kicks, cpu))
  for n = 1, N do
    if time[n + 1] > 0 and out[n + 1] > 0 then
      local F = out[n + 1] / time[n + 1]
      flux_file:row{ v0, n, time[n + 1], out[n + 1], F, F / (n * n),
                     f2 and f2.F(n) or 0 / 0, fp and fp.F(n) or 0 / 0 }
    end
  end
  flux_file:blank(); flux_file:blank()
  for n = 0, N do pdf_file:row{ v0, n, demon.asymmetry_of(N, n), pdf[n + 1] / total, sym[n + 1] } end
  pdf_file:blank(); pdf_file:blank()
end
flux_file:close()
pdf_file:close()

columns.write(opt.outdir .. "/eggers_fits.dat", {
  title = "Eggers' fit per v0: B = a N^2 of A n^2 exp(-a n^2) (n >= 2, weights = departures, errors\n"
    .. "scaled by the reduced chi^2); p, B of the free-exponent fit A n^p exp(-a n^2); eps_model: the\n"
    .. "largest |eps| of a stable fixed point of F(n) = F(N - n); eps_peak: the mode of the measured\n"
    .. "symmetrised pdf of |eps|; mfp_window: mean free path at the window height, denser side;\n"
    .. "kicks: lone runaways re-drawn (gravity_flux guard); balance: worst relative energy residual",
  params = params,
  names = { "v0", "B", "B_err", "p_free", "p_err", "B_free", "eps_model", "eps_peak", "mean_abs_eps",
            "mfp_window", "kicks", "collisions", "balance", "cpu_s" },
  rows = rows,
})

-- The model's pitchfork for p = 2, in B alone: 2 ln(x/(1-x)) = B (2x - 1).
local Bmax = 4
for _, r in ipairs(rows) do if r[2] == r[2] then Bmax = math.max(Bmax, r[2] * 1.15) end end
local pitch = {}
for i = 0, 200 do
  local B = Bmax * i / 200
  local eps = 0
  for _, r in ipairs(flux.fixed_points(function(n) return n * n * math.exp(-B * n * n) end, 1)) do
    if r.stable then eps = math.max(eps, math.abs(r.eps)) end
  end
  pitch[#pitch + 1] = { B, eps, B > 4 and 0 or 0 / 0 }
end
columns.write(opt.outdir .. "/eggers_pitchfork.dat", {
  title = "Eggers' model (p = 2): the stable asymmetry |eps| against B; eps_unstable: the symmetric state past B = 4\n" ..
          "nan: no unstable symmetric state (B <= 4)",
  params = params, names = { "B", "eps_stable", "eps_unstable" }, rows = pitch,
})

-- ** Figures ****************************************************************

local plots_flux, plots_pdf = {}, {}
for i, v0 in ipairs(v0s) do
  plots_flux[#plots_flux + 1] = string.format(
    "'eggers_flux.dat' index %d u ($2**2):($4 >= 5 ? $6 : 1/0) w p ls %d t 'v_0 = %g', '' index %d u ($2**2):($7/$2**2) w l ls %d notitle",
    i - 1, i, v0, i - 1, i)
  plots_pdf[#plots_pdf + 1] = string.format("'eggers_pdf.dat' index %d u 3:5 w l ls %d t 'v_0 = %g'", i - 1, i, v0)
end
local styles = {}
for i = 1, #v0s do
  styles[#styles + 1] = string.format("set style line %d lc rgb hsv2rgb(%g, 0.9, 0.8) pt 7 ps 0.6 lw 2",
    i, 0.8 * (i - 1) / math.max(1, #v0s - 1))
end
local script = table.concat({
  "# Eggers' flux function and bifurcation: gnuplot eggers.gp (from this folder)",
  "set terminal pngcairo size 900,650 font ',11'",
  table.concat(styles, "\n"),
  "set output 'eggers_flux.png'",
  "set title \"Flux out of a compartment holding n grains (n with >= 5 departures), and Eggers' form A n^2 exp(-a n^2)\"",
  "set xlabel 'n^2'", "set ylabel 'F(n) / n^2'", "set logscale y", "set format y '10^{%L}'",
  "set key outside right",
  "plot " .. table.concat(plots_flux, ", \\\n  "),
  "unset logscale y", "set format y '%g'",
  "set terminal pngcairo size 1200,520 font ',11'",
  "set output 'eggers_bifurcation.png'",
  "set multiplot layout 1,2",
  "set title 'Measured distribution of the asymmetry (symmetrised)'",
  "set xlabel '{/Symbol e} = (N - 2 N_{left}) / 2N'", "set ylabel 'probability'",
  "set key inside top center",
  "plot " .. table.concat(plots_pdf, ", \\\n  "),
  "set title \"Eggers' pitchfork: model (lines) and measured peaks of the pdf\"",
  "set xlabel 'B = a N^2 (fitted)'", "set ylabel '{/Symbol e}'", "set key bottom left",
  "set yrange [-0.55:0.55]",
  "plot 'eggers_pitchfork.dat' u 1:2 w l lw 2 lc 'black' t 'model, stable', \\",
  "  '' u 1:(-$2) w l lw 2 lc 'black' notitle, '' u 1:3 w l dt 2 lw 2 lc 'black' t 'model, unstable', \\",
  "  'eggers_fits.dat' u 2:8:3 w xerrorbars pt 7 lc 'red' t 'measured pdf peak', \\",
  "  '' u 2:(-$8):3 w xerrorbars pt 7 lc 'red' notitle, \\",
  "  '' u 2:9 w p pt 6 lc 'blue' t 'measured <|{/Symbol e}|>'",
  "unset multiplot",
}, "\n") .. "\n"
local drawn = report.figure(opt.outdir, "eggers.gp", script)
print(string.format("# %s: %s%s; %.1f s", opt.outdir, "eggers_flux.dat eggers_pdf.dat eggers_fits.dat eggers_pitchfork.dat eggers.gp",
  drawn and " eggers_flux.png eggers_bifurcation.png" or "", os.clock() - t_start))
