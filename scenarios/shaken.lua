-- SPDX-License-Identifier: GPL-3.0-or-later
-- shaken.lua — the granular demon on a plate that really shakes: Eggers'
-- two compartments under gravity (the set-up of scenarios/eggers.lua, the
-- experiments of Schlichting & Nordmeier, van der Weele, Eggers), driven
-- by a sinusoidal floor at finite amplitude, beside the same system on the
-- paper's saw-tooth floor.
--
-- The floor is { vibrating = { amplitude = A, frequency = f } }: its
-- surface at A (1 + sin 2 pi f t), peak speed U = 2 pi f A; f is fixed
-- (Gamma = A (2 pi f)^2 / g = 2 pi f U / g, 6 to 25 here: grains are
-- thrown, not carried), and the shaking strength is U (with g = sigma = 1).
-- The saw-tooth floor at v0 is run at the same numbers, v0 = U.
--
-- What differs, in Eggers' picture (docs/paper.md, "A plate that really
-- shakes", derives it).  A saw-tooth floor gives a grain arriving at w
-- the energy 2 m v0 (v0 + w): its power into a compartment of n grains is
-- n m g v0, the plate's speed times the weight it carries, and against a
-- collisional loss ~ n^2 sqrt(T) the temperature falls as 1/n^2: Eggers'
-- F(n) ~ n^2 exp(-a n^2).  A sine plate gives, on average over its phase
-- (hits weighted by the relative speed w + u), 2 m U^2 whatever w: its
-- power is ~ n U^2 / sqrt(T), the temperature falls as 1/n, and the flux
-- through the window would become F(n) ~ n^(3/2) exp(-a n), whose
-- symmetric state breaks at a N = 3 instead of a N^2 = 4 — for a hot gas
-- (w >> U).  Both forms are fitted (free exponent p each) to the flux
-- function the engine tallies, and their chi^2 per degree of freedom says
-- which the data follow (Eggers': the dense compartment is cold).  The
-- floor's power over its force, v_eff (v0 for the saw-tooth; for the sine
-- at most U / sqrt 2 from the grains faster than the plate, U from the
-- slow ones), is measured too: if the power per unit weight
-- is what unmixes the compartments, the sine unmixes where its v_eff
-- reaches the saw-tooth's v0*.  And a
-- test, not a fit: each model fitted on the run started with every grain
-- on the left predicts the stable asymmetry, and the run started mixed
-- (another seed) measures it.
--
--   demon scenarios/shaken.lua [quick|smoke] [seed=N] [OUTDIR]     (default out/shaken)
--
-- Writes shaken_fits.dat (one row per floor and strength: <|eps|>, both
-- fits), shaken_flux.dat (F(n), one block per floor and strength),
-- shaken.gp and, with gnuplot, shaken.png.  Units: sigma = m = g = 1.

local walls = require "demon.gravity_walls"
local flux = require "demon.gravity_flux"
local report = require "demon.gravity_report"
local columns = require "demon.columns"
local args = require "demon.args"

local opt = report.options(arg, "shaken", {
  about = "Eggers' demon on a sine plate at finite amplitude beside the saw-tooth floor: <|eps|> against the shaking strength, and the flux function's form.",
  modes = { full = "2 floors x 9 strengths x 3 pairs of runs: about 4 min of one core",
            quick = "2 floors x 4 strengths, one pair: under 10 s", smoke = "a few seconds (for the tests)" },
  keys = { { "pairs", { full = 3, quick = 1, smoke = 1 }, "pairs of runs (one started left, one mixed) at each point",
             args.whole(1) } },
})

local N = 100                 -- grains in all
local alpha = 0.7             -- restitution, every pair
local width, height = 100, 200  -- two compartments 50 x 200; the ceiling elastic
local window_at, window_width = 20, 4
local tc = 1e-4               -- TC model (collisions, and hits on the plate)
local f = 1                   -- the sine plate's frequency
local Us = opt.smoke and { 1.5, 3 } or opt.quick and { 1.2, 1.6, 2.2, 3 }
  or { 1, 1.2, 1.4, 1.6, 1.8, 2.2, 2.6, 3, 4 }
local run_time = opt.smoke and 1500 or opt.quick and 6000 or 30000
local skip = 0.2 * run_time
local every = 5

report.folder(opt.outdir)
local mode = opt.smoke and "smoke" or opt.quick and "quick" or "full"
local params = {
  { "scenario", "shaken" }, { "N", N }, { "alpha", alpha }, { "gravity", 1 },
  { "width", width }, { "height", height }, { "window_at", window_at },
  { "window_width", window_width }, { "tc", tc }, { "sine_frequency", f }, { "run_time", run_time },
  { "skip", skip }, { "pairs", opt.pairs }, { "seed", opt.seed }, { "mode", mode },
  { "demon", demon.version },
}

local floors = {
  { name = "sine", label = "sine plate, peak speed U",
    wall = function(U) return { vibrating = { amplitude = U / (2 * math.pi * f), frequency = f } } end },
  { name = "sawtooth", label = "saw-tooth floor, v_0 = U",
    wall = function(U) return { sawtooth = U } end },
}

-- One run: every grain in compartment 1 ("left", so that the relaxation
-- sweeps F(n) over all n) or spread over the box ("mixed").
local function one_run(floor, U, start, seed)
  local sim <close> = demon.new {
    species = { { name = "grain", count = start == "mixed" and N or 0 } },
    width = width, height = height, restitution = alpha, gravity = 1,
    temperature = U * U, walls = { bottom = floor.wall(U) },
    separators = walls.window { x = 0.5, at = window_at, width = window_width, height = height },
    seed = seed, tc = tc, flux = true,
  }
  if start == "left" then sim:add { count = N, compartment = 1, temperature = U * U } end
  local t = flux.tally(sim)
  local guard = flux.guard(sim, { temperature = U * U, tally = t })
  local e0, tot0 = sim:energy() + sim:potential_energy(), sim:totals()
  sim:run { time = skip, every = every, call = function() guard:check() end }
  t:collect()
  local before = {}
  for n = 0, N do before[n + 1] = t.time[1][n + 1] or 0 end
  sim:run { time = run_time - skip, every = every, call = function() guard:check() end }
  t:collect()
  local pdf = {}
  for n = 0, N do pdf[n + 1] = (t.time[1][n + 1] or 0) - before[n + 1] end
  local tot = sim:totals()
  local balance = (sim:energy() + sim:potential_energy() - e0)
    - (tot.energy_in - tot0.energy_in - (tot.energy_lost - tot0.energy_lost) + guard.energy)
  local time, out = t:pooled()
  -- the floor's speed as the momentum it gives sees it: its power over
  -- the force it exerts (the saw-tooth's v0 exactly)
  local given = tot.wall_energy.bottom - tot0.wall_energy.bottom
  local pushed = -(tot.wall_impulse.bottom.y - tot0.wall_impulse.bottom.y)   -- what the floor gave
  return { time = time, out = out, pdf = pdf, kicks = guard.kicks, events = tot.events - tot0.events,
           given = given, pushed = pushed,
           balance = balance / (e0 + tot.energy_in - tot0.energy_in) }
end

local function reduced(fit) return fit and fit.dof > 0 and fit.chi2 / fit.dof or 0 / 0 end
local function value(fit, key) return fit and fit[key] or 0 / 0 end
local function num(x) return x == x and string.format("%.3g", x) or "-" end   -- "-": no fit

-- The largest |eps| of a stable fixed point of a fitted flux model (nan
-- without a fit), and the most probable |eps| of a run's time at each n.
local function predicted_eps(fit)
  if not fit then return 0 / 0 end
  local eps = 0
  for _, r in ipairs(flux.fixed_points(fit.F, N)) do
    if r.stable then eps = math.max(eps, math.abs(r.eps)) end
  end
  return eps
end
local function measured_eps(pdf)
  local sym = {}
  for n = 0, N do sym[n + 1] = 0.5 * (pdf[n + 1] + pdf[N - n + 1]) end
  return math.abs(demon.asymmetry_of(N, report.mode(sym, 1, N // 2 + 1) - 1))
end

local flux_file = columns.open(opt.outdir .. "/shaken_flux.dat", {
  title = "the flux function F(n) = departures / time at n, both compartments and both runs pooled;\n"
    .. "fit_q2: A n^p exp(-a n^2) (Eggers' form, p free); fit_q1: A n^p exp(-a n) (the sine plate's, p free);\n"
    .. "one block per floor (0: sine, 1: saw-tooth) and strength U; nan: no fit (too few populations with departures)",
  params = params,
  names = { "floor", "U", "n", "time_at_n", "departures", "F", "fit_q2", "fit_q1" },
})

local rows, t_start = {}, os.clock()
print(string.format("# shaken: N = %d, alpha = %g, box %g x %g, window %g..%g, sine at f = %g, %s, seed %d, demon %s",
  N, alpha, width, height, window_at, window_at + window_width, f, mode, opt.seed, demon.version))
print("# floor      U <|eps|>    err  v_eff p(q=2) chi2/dof p(q=1) chi2/dof B(q=1) tests  meas. pred2  pred1 err(p2-m) kicks  cpu_s")
-- mean and standard error of a list (nan for fewer than two)
local function mean_err(list)
  local m, v = 0, 0
  for _, x in ipairs(list) do m = m + x end
  m = m / #list
  for _, x in ipairs(list) do v = v + (x - m) ^ 2 end
  return m, #list > 1 and math.sqrt(v / (#list - 1) / #list) or 0 / 0
end

for fi, floor in ipairs(floors) do
  for iu, U in ipairs(Us) do
    local c0 = os.clock()
    local time, out, runs, tests = {}, {}, {}, {}
    local given, pushed, kicks, events, balance = 0, 0, 0, 0, 0
    for i = 1, N + 1 do time[i], out[i] = 0, 0 end
    for k = 1, opt.pairs do
      local seed = opt.seed * 100000 + 1000 * k + 100 * fi + 2 * iu
      local a, b = one_run(floor, U, "left", seed), one_run(floor, U, "mixed", seed + 1)
      for _, r in ipairs { a, b } do
        local total, mean_abs = 0, 0
        for i = 1, N + 1 do
          time[i] = time[i] + (r.time[i] or 0)
          out[i] = out[i] + (r.out[i] or 0)
          total = total + r.pdf[i]
        end
        for n = 0, N do mean_abs = mean_abs + math.abs(demon.asymmetry_of(N, n)) * r.pdf[n + 1] / total end
        runs[#runs + 1] = mean_abs
        given, pushed, kicks, events = given + r.given, pushed + r.pushed, kicks + r.kicks, events + r.events
        balance = math.max(balance, math.abs(r.balance))
      end
      -- The test of the flux model: fitted on the "left" run alone, its
      -- stable asymmetry predicted, against the "mixed" run's, measured
      -- (n = 1 left out of every fit, as in eggers.lua: a lone grain's
      -- energy is the guard's).
      local held2 = flux.fit(a.time, a.out, { N = N, nmin = 2, q = 2 })
      local held1 = flux.fit(a.time, a.out, { N = N, nmin = 2, q = 1 })
      tests[#tests + 1] = { predicted_eps(held2), predicted_eps(held1), measured_eps(b.pdf) }
    end
    local f2 = flux.fit(time, out, { N = N, nmin = 2, q = 2 })
    local f1 = flux.fit(time, out, { N = N, nmin = 2, q = 1 })
    local mean_abs, mean_abs_err = mean_err(runs)
    -- the tests that could be made (a left run that stayed clustered has no fit)
    local pred2, pred1, measured, miss = {}, {}, {}, {}
    for _, t in ipairs(tests) do
      if t[1] == t[1] then
        pred2[#pred2 + 1], pred1[#pred1 + 1], measured[#measured + 1] = t[1], t[2], t[3]
        miss[#miss + 1] = t[1] - t[3]
      end
    end
    local nan = 0 / 0
    local p2, p1, meas = #pred2 > 0 and mean_err(pred2) or nan, #pred1 > 0 and mean_err(pred1) or nan,
                         #measured > 0 and mean_err(measured) or nan
    local miss_mean, miss_err = nan, nan
    if #miss > 0 then miss_mean, miss_err = mean_err(miss) end
    local v_eff = given / pushed
    local cpu = os.clock() - c0
    rows[#rows + 1] = { fi - 1, U, mean_abs, mean_abs_err, v_eff, value(f2, "p"), value(f2, "p_err"), reduced(f2),
                        value(f2, "B"), value(f1, "p"), value(f1, "p_err"), reduced(f1), value(f1, "B"), #miss,
                        meas, p2, p1, miss_mean, miss_err, kicks, events, balance, cpu }
    local r = rows[#rows]
    print(string.format("%8s %5.2f %6.3f %6s %6.3f %6s %7s %6s %7s %6s %2d %6s %6s %6s %7s %5d %6.1f", floor.name, U,
                        mean_abs, num(mean_abs_err), v_eff, num(r[6]), num(r[8]), num(r[10]), num(r[12]), num(r[13]),
                        #miss, num(meas), num(p2), num(p1), num(miss_err), kicks, cpu))
    for n = 1, N do
      if time[n + 1] > 0 and out[n + 1] > 0 then
        flux_file:row { fi - 1, U, n, time[n + 1], out[n + 1], out[n + 1] / time[n + 1],
                        f2 and f2.F(n) or 0 / 0, f1 and f1.F(n) or 0 / 0 }
      end
    end
    flux_file:blank(); flux_file:blank()
  end
end
flux_file:close()

columns.write(opt.outdir .. "/shaken_fits.dat", {
  title = "per floor (0: sine plate at frequency f, peak speed U; 1: saw-tooth floor at v0 = U) and strength U, over\n"
    .. "`pairs` pairs of runs (one started with every grain on the left, one mixed, each its own seed):\n"
    .. "mean_abs_eps = <|eps|> after the transients, the mean over the runs, and its standard error;\n"
    .. "v_eff = the floor's energy given / momentum given (its speed as its force sees it: v0 for the saw-tooth);\n"
    .. "fits of ln F = c + p ln n - a n^q to the pooled flux function (n >= 2, weights = departures; p_err scaled\n"
    .. "by the reduced chi^2 when above 1), q = 2 (Eggers) and q = 1 (the sine plate's hot-gas form); B = a N^q\n"
    .. "(the symmetric state is unstable from B = p 2^q / q on);\n"
    .. "the test of the model, on the `tests` pairs whose left run could be fitted: eps_measured = the most\n"
    .. "probable |eps| of the mixed run, eps_pred_q2, eps_pred_q1 = the largest stable |eps| of the flux model\n"
    .. "fitted on the left run alone (means over the pairs); miss = pred_q2 - measured, its mean and standard error;\n"
    .. "kicks: lone runaways re-drawn (gravity_flux guard); balance: worst relative energy residual\n"
    .. "nan: no fit (too few populations with 5 departures or more: runs that stayed clustered), or no error (one run or pair)",
  params = params,
  names = { "floor", "U", "mean_abs_eps", "mean_abs_err", "v_eff", "p_q2", "p_err_q2", "chi2dof_q2", "B_q2",
            "p_q1", "p_err_q1", "chi2dof_q1", "B_q1", "tests", "eps_measured", "eps_pred_q2", "eps_pred_q1",
            "miss", "miss_err", "kicks", "events", "balance", "cpu_s" },
  rows = rows,
})

-- ** The figure ***************************************************************
-- the sine plate's flux functions that could be fitted (a run that stayed
-- clustered has too few departures)
local nU = #Us
local flux_plots = {}
for iu, U in ipairs(Us) do
  if rows[iu][10] == rows[iu][10] then   -- p_q1: the sine's fit exists
    flux_plots[#flux_plots + 1] = string.format(
      "'shaken_flux.dat' index %d u 3:($5 >= 5 ? $6/$3**1.5 : 1/0) w p ls %d t 'U = %g', '' index %d u 3:($8/$3**1.5) w l ls %d notitle",
      iu - 1, iu, U, iu - 1, iu)
  end
end
if #flux_plots == 0 then flux_plots[1] = "[0:1] [1e-3:1] NaN t 'no flux function could be fitted'" end
local styles = {}
for i = 1, nU do
  styles[#styles + 1] = string.format("set style line %d lc rgb hsv2rgb(%g, 0.9, 0.8) pt 7 ps 0.6 lw 2",
                                      i, 0.8 * (i - 1) / math.max(1, nU - 1))
end
local script = table.concat({
  "# The demon on a sine plate beside the saw-tooth floor: gnuplot shaken.gp (from this folder)",
  "set terminal pngcairo size 1200,520 font ',11'",
  table.concat(styles, "\n"),
  "set output 'shaken.png'",
  "set multiplot layout 1,2 title " .. string.format("\"Eggers' demon (N = %d, {/Symbol a} = %g) on a shaken floor (demon, %s)\"", N, alpha, mode),
  "set title 'the asymmetry against the shaking strength'",
  "set xlabel 'floor speed (sine: peak U, or v_{eff}; saw-tooth: v_0)'", "set ylabel '<|{/Symbol e}|>'",
  "set yrange [0:0.6]", "set key top right font ',9'",
  "plot 'shaken_fits.dat' u ($1 == 0 ? $2 : 1/0):3 w lp pt 7 lc rgb '#3b528b' t 'sine plate, f = " .. f .. ", against U', \\",
  "     '' u ($1 == 0 ? $5 : 1/0):3 w lp pt 6 dt 2 lc rgb '#3b528b' t 'sine plate, against v_{eff} = power / force', \\",
  "     '' u ($1 == 1 ? $2 : 1/0):3 w lp pt 5 lc rgb '#e8590c' t 'saw-tooth floor (v_{eff} = v_0 = U)'",
  "set title 'sine plate: F(n) / n^{3/2} (points) and the fit A n^p e^{-a n} (lines)'",
  "set xlabel 'n'", "set ylabel 'F(n) / n^{3/2}'", "set yrange [*:*]", "set logscale y", "set format y '10^{%L}'",
  "set key outside right",
  "plot " .. table.concat(flux_plots, ", \\\n  "),
  "unset multiplot",
}, "\n") .. "\n"
local drawn = report.figure(opt.outdir, "shaken.gp", script)
print(string.format("# %s: shaken_fits.dat shaken_flux.dat shaken.gp%s; %.1f s", opt.outdir,
                    drawn and " shaken.png" or "", os.clock() - t_start))
