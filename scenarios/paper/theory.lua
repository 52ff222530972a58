-- SPDX-License-Identifier: GPL-3.0-or-later
-- theory.lua — beyond the paper: predicting the demon from its flux map.
--
-- In Eggers' picture, extended to two species, a compartment holding a
-- heavy and b light grains loses grains of species k through the opening
-- at a rate F_k(a, b) of its own state only.  From that map alone follow
--   * the flux balance da/dt = F_1(N1-a, N2-b) - F_1(a, b) (and likewise
--     for b): its stable fixed points against N are a predicted
--     bifurcation diagram, eps_1*(N), eps_2*(N), and N*;
--   * the birth-death chain on (a, b) with these rates: its stationary law
--     predicts the pdf of eps and eps_i, and its first-passage times the
--     mean residence in an asymmetric state.
-- The map is measured from the engine's exact joint tallies (sim:flux_joint)
-- of the runs of Figs. 2-4 (point.lua), two ways:
--   pooled: one map from every N (the picture's hypothesis: F depends on
--           the compartment's state only) — a genuine prediction;
--   local:  one map per N, from that N's runs — how far the Markov picture
--           goes when the map is right by construction (its stationary law
--           reproduces the measured pdf up to the smoothing of the fit; its
--           residence times test the absence of memory).
-- Each is set against what the same runs measure.
-- And the Markov picture itself, with no map (demon.markov): successive
-- increments of the series given the state (a, b), against Markov
-- surrogates of the runs, and the squared increments per jump of the
-- tallies (jumps undone within a sample).
--
--   demon scenarios/paper/theory.lua [quick|smoke] [OUTDIR] [runs=DIR] [jobs=K] [seeds=S]
--         [ratio=3] [degree=4] [size=slide]
--
--   full : point.lua runs N = 200..1600 (those of fig2 when runs= is the same folder), 4 seeds,
--          and 8 more seeds at N = 750, 800 for the flips; 2e4 collisions per particle each.
--   quick: N = 200..1200 step 200, 1 seed, 2000 coll./particle: under two minutes.
--   smoke: seconds.
-- Writes theory_fits.dat, theory_bifurcation.dat, theory_points.dat,
-- theory_pdf.dat, theory_flips.dat, theory.gp, theory.png.

local paper = require "demon.paper"
local analysis = require "demon.analysis"
local columns = require "demon.columns"
local flux = require "demon.flux"
local chain = require "demon.chain"
local sweep = require "demon.sweep"

local t0 = paper.clock()
local function finite(v) return type(v) == "number" and v == v and v ~= math.huge and v ~= -math.huge end
-- A value of a table, or "-" where there is none (a map not fitted, a
-- chain that found no state): never "nan" or "inf" for a reader to decode.
local function cell(fmt, v) return finite(v) and string.format(fmt, v) or "-" end
local args = require "demon.args"
local opt = paper.runs_options(arg, {
  about = "Beyond the paper: the demon predicted from its measured two-species flux map (bifurcation, pdf, residence times).",
  modes = { full = "the runs of fig2 (when runs= is the same folder) and 8 more seeds at N = 750, 800: about 30 min of one core without them",
            quick = "under two minutes of one core", smoke = "seconds" },
  keys = { { "ratio", 3, "the mass ratio m1/m2", args.positive },
           { "degree", { full = 4, quick = 4, smoke = 1 }, "the degree of the fitted flux map", args.whole(0) },
           { "max_window", "the mode's", "the widest smoothing window, in populations", args.whole(1) },
           { "chains", "the mode's", "the N whose birth-death chains are solved (the slowest part: a cube of the window)",
             args.list(args.whole(2)) },
           { "boot", { full = 10, quick = 2, smoke = 2 }, "bootstrap resamples of the runs for the errors of the predictions",
             args.whole(2) },
           { "surrogates", { full = 40, quick = 10, smoke = 4 }, "Markov surrogates of the runs for the null of the Markov test",
             args.whole(2) } },
})
local ratio = opt.ratio
local degree = opt.degree
local sets = {
  full  = { Ns = { 200, 400, 600, 700, 750, 800, 900, 1000, 1200, 1400, 1600 }, pdfs = { 600, 750, 800, 1000 }, Nstep = 10, window = 301 },
  quick = { Ns = { 200, 400, 600, 800, 1000, 1200 }, pdfs = { 600, 800, 1000 },
            chains = { 400, 600, 800, 1000 }, Nstep = 40, window = 151 },
  smoke = { Ns = { 40, 80 }, pdfs = { 40, 80 }, Nstep = 40, window = 41 },
}
local S = sets[opt.mode]
if opt.given.chains then S.chains = opt.chains end
S.flips = paper.flip_points[opt.mode].Ns          -- with more seeds (paper.seeds_at)
paper.sweep_points(opt, opt.runs, S.Ns, { ratio }, opt.seeds, arg)
paper.sweep_flip_points(opt, opt.runs, { ratio }, arg)

-- ** The runs: joint tallies, samples, series ********************************

local wanted = {}
for _, N in ipairs(S.Ns) do wanted[N] = true end
for _, N in ipairs(S.flips) do wanted[N] = true end
local byN = {}          -- N -> { records = {}, results = {}, series = {}, seeds = {} }, one entry a run
for _, r in ipairs(sweep.results(opt.runs)) do
  local v = r.values
  if v.ratio == ratio and wanted[v.N] and v.seed <= paper.seeds_at(opt, v.N) then
    local ok, jt = pcall(paper.point_joint, r.path)
    if not ok then error("theory.lua: " .. tostring(jt), 0) end
    local g = byN[v.N]
    if not g then g = { N = v.N, records = {}, results = {}, series = {}, seeds = {} }; byN[v.N] = g end
    local res = columns.read(r.path)
    g.records[#g.records + 1] = flux.record(jt)
    g.results[#g.results + 1] = res
    g.seeds[#g.seeds + 1] = v.seed
    g.series[#g.series + 1] = paper.point_series(r.path)
  end
end
local Ns = {}
for N in pairs(byN) do Ns[#Ns + 1] = N end
table.sort(Ns)
if #Ns == 0 then error("theory.lua: no runs of point.lua with ratio=" .. ratio .. " in " .. opt.runs, 0) end

-- ** The maps and their fits *************************************************

local all = {}
for _, N in ipairs(Ns) do for _, rec in ipairs(byN[N].records) do all[#all + 1] = rec end end
local pooled = { map = flux.map(all) }
local function fit_both(m)
  local f = { map = m }
  local ok, e = pcall(function()
    f.F1 = flux.fit(m, 1, { degree = degree })
    f.F2 = flux.fit(m, 2, { degree = degree })
  end)
  if not ok then f.error = e; io.stderr:write("theory.lua: ", tostring(e), "\n") end
  return f
end
pooled = fit_both(pooled.map)
local locals = {}
for _, N in ipairs(Ns) do locals[N] = fit_both(flux.map(byN[N].records)) end

-- Pearson's chi-square per state of a map's departures against a fit
-- (states expecting >= 5): about 1 if the fit is the map's law.  Against
-- the pooled fit, an N's own map tells whether the rates depend on the
-- compartment's state only (the picture's hypothesis) or on N as well.
local function pearson(m, F, k)
  local chi, cells = flux.pearson(m, F, k)
  return cells > 0 and chi / cells or 0 / 0
end

local fit_rows = {}
local function fit_row(label_N, f)
  if f.error then return end
  local p1, p2 = 0 / 0, 0 / 0
  if label_N > 0 and not pooled.error then p1, p2 = pearson(f.map, pooled.F1, 1), pearson(f.map, pooled.F2, 2) end
  fit_rows[#fit_rows + 1] = { label_N, f.F1.states, f.F1.chisq / f.F1.dof, f.F2.states, f.F2.chisq / f.F2.dof, p1, p2 }
end
fit_row(0, pooled)
for _, N in ipairs(Ns) do fit_row(N, locals[N]) end
paper.write(opt.out .. "/theory_fits.dat", {
  title = "Fits of the flux map F_k(a, b) = n_k exp P(a/s, b/s), P of total degree " .. degree ..
          ", m1/m2 = " .. ratio .. "\n" ..
          "N = 0: the pooled map (every N); chi2_dof: Pearson chi-square of the departures per degree of freedom\n" ..
          "(1 if departures were Poisson about the fit; over the states expecting >= 5 departures);\n" ..
          "chi2_pooled: that N's departures against the pooled fit, per state (1 if the rates depended on the\n" ..
          "compartment's own state only); nan: no value (the pooled map's row has no chi2_pooled)",
  params = paper.common_params { { "mass_ratio", ratio }, { "degree", degree }, { "runs", opt.runs } },
  names = { "N", "states_heavy", "chi2_dof_heavy", "states_light", "chi2_dof_light",
            "chi2_pooled_heavy", "chi2_pooled_light" }, rows = fit_rows })

-- Where a map may be trusted: states it has data for (to the nearest
-- integer state).
local function inside_of(m)
  return function(a, b) return flux.visited(m, math.floor(a + 0.5), math.floor(b + 0.5)) end
end

-- ** The deterministic prediction: the bifurcation diagram *********************

-- The first N where the symmetric state's growth rate turns >= 0 (linear
-- between the N of the scan), from a list of { N, growth }; nan: none.
local function first_crossing(list)
  for q = 2, #list do
    local a, b = list[q - 1], list[q]
    if a[2] < 0 and b[2] >= 0 then return a[1] + (b[1] - a[1]) * (-a[2]) / (b[2] - a[2]) end
  end
  return 0 / 0
end

-- N* of a fitted map's flux balance: the symmetric state's growth on the
-- scan N = 100 .. 2000.
local function Nstar_of(f)
  local list = {}
  for N = 100, 2000, S.Nstep do
    local N1, N2 = paper.split(N)
    list[#list + 1] = { N, flux.balance(f.F1, f.F2, N1, N2).symmetric().growth }
  end
  return first_crossing(list)
end

local bif = {}
local Nstar_pooled = 0 / 0
if not pooled.error then
  local growths = {}
  for N = 100, 2000, S.Nstep do
    local N1, N2 = paper.split(N)
    local bal = flux.balance(pooled.F1, pooled.F2, N1, N2, { inside = inside_of(pooled.map) })
    local sym = bal.symmetric()
    local best = bal.stable_branch()
    bif[#bif + 1] = { N, sym.growth, best and best.eps1 or 0 / 0, best and best.eps2 or 0 / 0,
                      best and best.eps or 0 / 0 }
    growths[#growths + 1] = { N, sym.growth }
  end
  Nstar_pooled = first_crossing(growths)
end
paper.write(opt.out .. "/theory_bifurcation.dat", {
  title = "The flux balance of the pooled map, m1/m2 = " .. ratio .. ": growth rate of the symmetric state\n" ..
          "(largest real part of the Jacobian's eigenvalues; > 0: unstable) and the stable asymmetric fixed point\n" ..
          "(eps_i = (N_i - 2 n_i^L)/(2 N_i); nan: none where the map has data). N* = " ..
          (Nstar_pooled == Nstar_pooled and string.format("%.0f", Nstar_pooled) or "none in reach"),
  params = paper.common_params { { "mass_ratio", ratio }, { "degree", degree }, { "N_star", Nstar_pooled } },
  names = { "N", "growth_sym", "eps1", "eps2", "eps" }, rows = bif })

-- ** The stochastic prediction: the chain's stationary law ************************

-- Distributions of eps, eps_1, eps_2 from a law P(i, j) on the left
-- compartment's state (flat, index i (N2 + 1) + j + 1).
local function marginals(P, N1, N2)
  local tot, w1, w2 = {}, {}, {}
  for n = 0, N1 + N2 do tot[n + 1] = 0 end
  for i = 0, N1 do w1[i + 1] = 0 end
  for j = 0, N2 do w2[j + 1] = 0 end
  for i = 0, N1 do
    for j = 0, N2 do
      local p = P[i * (N2 + 1) + j + 1] or 0
      tot[i + j + 1] = tot[i + j + 1] + p
      w1[i + 1] = w1[i + 1] + p
      w2[j + 1] = w2[j + 1] + p
    end
  end
  return { total = analysis.lattice(tot, N1 + N2), heavy = analysis.lattice(w1, N1), light = analysis.lattice(w2, N2) }
end

-- The measured law: the exact time at each left state, pooled over runs
-- and symmetrised ((i, j) and (N1 - i, N2 - j) alike), as the chain's
-- stationary law is: above the transition a run of 2e4 collisions per
-- particle stays in one of the two asymmetric states.
local function measured_law(records, N1, N2)
  local P = {}
  for _, r in ipairs(records) do
    for q = 1, #r.n1 do
      local s = r.n1[q] * (N2 + 1) + r.n2[q] + 1
      local m = (N1 - r.n1[q]) * (N2 + 1) + (N2 - r.n2[q]) + 1
      P[s] = (P[s] or 0) + r.time[q] / 2
      P[m] = (P[m] or 0) + r.time[q] / 2
    end
  end
  return P
end

-- Total variation distance between two lattice distributions of eps.
local function tv(d1, d2)
  local a, b, s1, s2 = {}, {}, 0, 0
  for i, x in ipairs(d1.x) do a[x] = d1.w[i]; s1 = s1 + d1.w[i] end
  for i, x in ipairs(d2.x) do b[x] = d2.w[i]; s2 = s2 + d2.w[i] end
  local d = 0
  for x, w in pairs(a) do d = d + math.abs(w / s1 - (b[x] or 0) / s2) end
  for x, w in pairs(b) do if not a[x] then d = d + w / s2 end end
  return d / 2
end

-- The chain's windows: in each layer i (heavy grains on the left), the
-- light populations j the runs visited at i or next to it (or their mirror
-- images: the chain's law is symmetric), widened by
-- 2 sqrt(N2) each way; a layer never visited takes its nearest visited
-- neighbour's.  Beyond them the measured law is nil and the predicted one
-- negligible (theory_points.dat's edge column says how much is there).
local function windows(records, N1, N2, pad)
  local lo, hi = {}, {}
  for _, r in ipairs(records) do
    for q = 1, #r.n1 do
      if r.time[q] > 0 then
        -- the state and its mirror image (the other asymmetric state)
        for _, st in ipairs { { r.n1[q], r.n2[q] }, { N1 - r.n1[q], N2 - r.n2[q] } } do
          local i, j = st[1], st[2]
          for di = -1, 1 do
            local k = i + di
            if k >= 0 and k <= N1 then
              lo[k] = math.min(lo[k] or j, j)
              hi[k] = math.max(hi[k] or j, j)
            end
          end
        end
      end
    end
  end
  local jlo, jhi = {}, {}
  for i = 0, N1 do
    local k, d = nil, 0
    while not k do
      if lo[i - d] then k = i - d elseif lo[i + d] then k = i + d end
      d = d + 1
    end
    jlo[i + 1] = math.max(0, lo[k] - pad)
    jhi[i + 1] = math.min(N2, hi[k] + pad)
  end
  -- neighbouring layers must share a state, or the chain falls apart
  for i = 2, N1 + 1 do
    if jlo[i] > jhi[i - 1] then jlo[i] = jhi[i - 1] end
    if jhi[i] < jlo[i - 1] then jhi[i] = jlo[i - 1] end
  end
  return jlo, jhi
end

-- The probability a law puts on the edges of the windows (how much the
-- windows cut off).
local function edge_mass(P, N2, jlo, jhi)
  local m = 0
  for i = 0, #jlo - 1 do
    local a, b = jlo[i + 1], jhi[i + 1]
    if a > 0 then m = m + (P[i * (N2 + 1) + a + 1] or 0) end
    if b < N2 and b > a then m = m + (P[i * (N2 + 1) + b + 1] or 0) end
  end
  return m
end

-- The chain of a map at N1, N2 and its stationary law, on windows wide
-- enough: from the runs' own (padded by 2 sqrt(N2)), doubled while the law
-- puts more than 1e-6 on their edges, up to windows of MAX_WINDOW states
-- a layer (the cost grows as its cube).  A window can also grow so wide
-- that the law across it spans more than a double's range (a map fitted
-- on few runs, whose rates fall steeply away from the states they saw):
-- the chain then says so, and the widest window that worked is the
-- answer, or, if the first fails, the pad is halved until one works.
-- Returns the chain, the law and what the law leaves on the windows'
-- edges.
local MAX_WINDOW = opt.given.max_window and opt.max_window or S.window
local function solve(f, records, N1, N2)
  local pad = math.ceil(2 * math.sqrt(N2))
  local best
  while true do
    local jlo, jhi = windows(records, N1, N2, pad)
    local c = chain.new(flux.rates(f.F1, f.F2, N1, N2, jlo, jhi))
    local ok, P = pcall(c.stationary, c)
    if not ok then
      if not tostring(P):match("range of a double") then error(P, 0) end
      if best then return table.unpack(best) end
      if pad <= 1 then error(P, 0) end
      pad = math.max(1, pad // 2)
    else
      local edge = edge_mass(P, N2, jlo, jhi)
      local widest = 0
      for i = 1, #jlo do widest = math.max(widest, jhi[i] - jlo[i] + 1) end
      best = { c, P, edge }
      if edge <= 1e-6 or widest >= math.min(N2 + 1, MAX_WINDOW) then return c, P, edge end
      pad = 2 * pad
    end
  end
end

local point_rows, pdf_blocks = {}, {}
local pdf_wanted = {}
for _, N in ipairs(S.pdfs) do pdf_wanted[N] = true end
local laws, star_of = {}, {}
for _, N in ipairs(Ns) do
  local g = byN[N]
  local N1, N2 = g.records[1].N1, g.records[1].N2
  local meas = marginals(measured_law(g.records, N1, N2), N1, N2)
  local s = paper.point_summary({ N = N, ratio = ratio, runs = g.results })
  star_of[N] = s.total.star           -- eps*, as fig3 has it: the same runs, the same estimator
  local row = { N, s.heavy.star, s.heavy.star_err, s.light.star, s.light.star_err, s.total.star }
  -- the opening against the mean free path 1/(2 sqrt 2 n sigma) in the
  -- dense and the dilute compartment at eps*
  local p = g.results[1].params
  local area = N * math.pi / 4 / p.packing
  local height = math.sqrt(area / p.aspect)
  local n_dense = N * (0.5 + s.total.star) / (area / 2)
  local n_dilute = N * (0.5 - s.total.star) / (area / 2)
  local knudsen = { p.y0 * height, 1 / (2 * math.sqrt(2) * n_dense), 1 / (2 * math.sqrt(2) * n_dilute) }
  local L = locals[N]
  -- deterministic, local map
  local det = { 0 / 0, 0 / 0, 0 / 0 }
  if not L.error then
    local bal = flux.balance(L.F1, L.F2, N1, N2, { inside = inside_of(L.map) })
    local best = bal.stable_branch()
    det = { bal.symmetric().growth, best and best.eps1 or 0, best and best.eps2 or 0 }
  end
  for _, v in ipairs(det) do row[#row + 1] = v end
  laws[N] = { measured = meas }
  local want_chain = not S.chains
  for _, M in ipairs(S.chains or {}) do if M == N then want_chain = true end end
  for _, which in ipairs { "local", "pooled" } do
    local f = which == "local" and L or pooled
    local d1, d2, dt, dist, edge = 0 / 0, 0 / 0, 0 / 0, 0 / 0, 0 / 0
    if not f.error and want_chain then
      local c, P
      c, P, edge = solve(f, g.records, N1, N2)
      local m = marginals(P, N1, N2)
      laws[N][which] = { law = m, chain = c, P = P }
      d1, d2, dt = analysis.most_probable(m.heavy), analysis.most_probable(m.light), analysis.most_probable(m.total)
      dist = tv(m.total, meas.total)
    end
    for _, v in ipairs { d1, d2, dt, dist, edge } do row[#row + 1] = v end
  end
  for _, v in ipairs(knudsen) do row[#row + 1] = v end
  point_rows[#point_rows + 1] = row
  if pdf_wanted[N] then pdf_blocks[#pdf_blocks + 1] = N end
end
paper.write(opt.out .. "/theory_points.dat", {
  title = "Measured and predicted order parameters, m1/m2 = " .. ratio .. ", one row per N\n" ..
          "meas: eps_i* of the pooled pdf of the runs (+- jackknife over seeds); det_local: the flux balance of that N's\n" ..
          "own map (growth of the symmetric state, stable eps_1, eps_2; 0: the symmetric state is the stable one);\n" ..
          "chain_local / chain_pooled: eps_i* of the birth-death chain's stationary law, with that N's map or the\n" ..
          "pooled one; tv_*: total variation distance between the chain's pdf of eps and the measured one;\n" ..
          "edge_*: the chain's probability on the edges of its windows (what the windows may cut off);\n" ..
          "opening: its height y0 L (sigma); mfp_*: the mean free path 1/(2 sqrt(2) n sigma) in the dense and dilute\n" ..
          "compartment at eps* (sigma)\n" ..
          "nan: no value (an error from a single run; a chain this mode does not solve; a map not fitted)",
  params = paper.common_params { { "mass_ratio", ratio }, { "degree", degree }, { "runs", opt.runs } },
  names = { "N", "meas_eps1", "meas_eps1_err", "meas_eps2", "meas_eps2_err", "meas_eps",
            "det_local_growth", "det_local_eps1", "det_local_eps2",
            "chain_local_eps1", "chain_local_eps2", "chain_local_eps", "tv_local", "edge_local",
            "chain_pooled_eps1", "chain_pooled_eps2", "chain_pooled_eps", "tv_pooled", "edge_pooled",
            "opening", "mfp_dense", "mfp_dilute" },
  rows = point_rows })

-- The pdfs of eps at a few N: one block each (gnuplot index).
do
  local w <close> = columns.open(opt.out .. "/theory_pdf.dat", {
    title = "pdf of eps = (N - 2 N_left)/(2N): measured (exact times, pooled over runs, symmetrised) and the chain's stationary\n" ..
            "law with that N's map (local) and with the pooled map; one block per N: " ..
            table.concat(pdf_blocks, ", "),
    params = paper.common_params { { "mass_ratio", ratio }, { "degree", degree } },
    names = { "N", "eps", "measured", "chain_local", "chain_pooled" } })
  for bi, N in ipairs(pdf_blocks) do
    if bi > 1 then w:blank(); w:blank() end    -- two blank lines: gnuplot's next index
    local L = laws[N]
    local function density(d)
      local out, sum = {}, 0
      if not d then return out end
      for i = 1, #d.w do sum = sum + d.w[i] end
      for i, x in ipairs(d.x) do out[string.format("%.9f", x + 0.0)] = d.w[i] / sum * N end
      return out
    end
    local pm = density(L.measured.total)
    local pl = density(L["local"] and L["local"].law.total)
    local pp = density(L.pooled and L.pooled.law.total)
    for n = 0, N do
      local x = analysis.asymmetry_of(N, n)
      local k = string.format("%.9f", x + 0.0)
      w:row { N, x, pm[k] or 0, pl[k] or 0, pp[k] or 0 }
    end
  end
end

-- ** Residence times ****************************************************************

-- Collisions per particle per unit time in a group's runs (to turn the
-- chain's times into the measured unit).
local function cpp_per_time(g)
  local c, t = 0, 0
  for _, res in ipairs(g.results) do c, t = c + res.params.collisions, t + res.params.sim_time end
  return 2 * c / (g.N * t)
end

-- The measured mean residence of a list of series (point.lua's .series)
-- with hysteresis h: total length / flips (nan: no flip), and the flips.
local function measured_residence(series, N, h)
  local list = {}
  for i, sr in ipairs(series) do
    local eps = {}
    for q = 1, #sr.columns.cpp do eps[q] = analysis.asymmetry_of(N, sr.columns.n1[q] + sr.columns.n2[q]) end
    list[i] = analysis.flips(sr.columns.cpp, eps, { h = h })
  end
  local fl = analysis.pool_flips(list)
  return fl.nflips > 0 and fl.mean or 0 / 0, fl
end

-- The chain's mean residence (collisions per particle at `rate`) from its
-- entrances into eps >= h to eps <= -h.
local function chain_residence(c, N, h, rate)
  local target = function(i, j) return analysis.asymmetry_of(N, i + j) <= -h end
  local inA = function(i, j) return analysis.asymmetry_of(N, i + j) >= h end
  return c:residence(inA, target).a * rate
end

local flip_rows = {}
for _, N in ipairs(S.flips) do
  local g = byN[N]
  if g then
    local N1, N2 = g.records[1].N1, g.records[1].N2
    local star = star_of[N]
    local h = star / 2
    if star == 0 then g.series = {} end        -- no asymmetric state: no flips to count
    local _, fl = measured_residence(g.series, N, h)
    local rate = cpp_per_time(g)
    local seen = fl.nflips > 0              -- no flip: no mean (nan, not inf)
    local row = { N, star, h, fl.nflips, fl.time, seen and fl.mean or 0 / 0,
                  seen and fl.mean / math.sqrt(fl.nflips) or 0 / 0 }
    for _, which in ipairs { "local", "pooled" } do
      local law = laws[N][which]
      local tau = 0 / 0
      if law and h > 0 then tau = chain_residence(law.chain, N, h, rate) end
      row[#row + 1] = tau
    end
    flip_rows[#flip_rows + 1] = row
  end
end
paper.write(opt.out .. "/theory_flips.dat", {
  title = "Mean residence in an asymmetric state (collisions per particle), m1/m2 = " .. ratio .. "\n" ..
          "measured: flips of eps in the runs' series with hysteresis +-h, h = eps*/2, mean = total length / flips\n" ..
          "(error: mean / sqrt(flips), exponential residences); chain_local / chain_pooled: mean first passage of the\n" ..
          "chain from its entrances into eps >= h to eps <= -h, in collisions per particle at the runs' collision rate\n" ..
          "nan: no value (no flip seen: no measured mean; no asymmetric state: no chain's)",
  params = paper.common_params { { "mass_ratio", ratio }, { "degree", degree } },
  names = { "N", "eps_star", "h", "flips", "length", "meas_mean", "meas_err", "chain_local", "chain_pooled" },
  rows = flip_rows })

-- ** Identities and predictions, out of sample *********************************
--
-- What the runs' tallies give exactly, whatever the dynamics (identities),
-- and what a map predicts of runs it was not fitted on (predictions).
--   identity: every state a run enters it leaves, but its first and last
--     (flux.tally_balance); so the time spent in each state is the
--     stationary law of the chain of the run's own rates, Markov or not,
--     and the own map's chain reproduces the pdf up to the fit's smoothing
--     (tv_local); its flux balance's fixed points and the sign of its
--     symmetric growth rate are readings of the same pdf (its maxima, its
--     curvature at 0): they locate N* as a measurement, with errors here.
--   predictions: the runs of each N in two halves, odd and even seeds; a
--     map fitted on one half predicts what the other half measures, both
--     ways.  Errors are bootstraps over runs (opt.boot resamples): of the
--     fitting half, refitted, for a prediction; of the tested half for a
--     measurement.  z = (predicted - measured) / both errors combined.
math.randomseed(20261224)       -- the bootstrap's draws: the same every run
local tests = {}
local function sd_of(list) return (analysis.finite_sd(list)) end
local resample = analysis.resample
-- The bootstrap error of value(runs): the spread of value over
-- (times or 1) x opt.boot resamples of the list of runs; nan for a single
-- run, which has no error.
local function boot_err(list, value, times)
  if #list < 2 then return 0 / 0 end
  local v = {}
  for b = 1, (times or 1) * opt.boot do v[b] = value(resample(list)) end
  return sd_of(v)
end
-- The runs of a group whose seeds pass keep(seed), as indices.
local function half(g, keep)
  local out = {}
  for i, seed in ipairs(g.seeds) do if keep(seed) then out[#out + 1] = i end end
  return out
end
local function pick(list, idx)
  local out = {}
  for q, i in ipairs(idx) do out[q] = list[i] end
  return out
end
local halves = { { "odd", function(seed) return seed % 2 == 1 end }, { "even", function(seed) return seed % 2 == 0 end } }
local function test_row(kind, what, N, fitted, tested, meas, meas_err, pred, pred_err)
  if pred ~= pred then tests[#tests + 1] = { kind, what, N, fitted, tested, meas, meas_err, pred, pred_err, 0 / 0 }; return end
  local both = math.sqrt((meas_err == meas_err and meas_err ^ 2 or 0) + (pred_err == pred_err and pred_err ^ 2 or 0))
  tests[#tests + 1] = { kind, what, N, fitted, tested, meas, meas_err, pred, pred_err,
                        both > 0 and (pred - meas) / both or 0 / 0 }
end

-- identity: the tallies' balance, every run
do
  local worst, runs = 0, 0
  for _, N in ipairs(Ns) do
    for _, rec in ipairs(byN[N].records) do worst, runs = math.max(worst, (flux.tally_balance(rec))), runs + 1 end
  end
  test_row("identity", "tally_unbalance_max", 0, "-", "all", worst, 0, 2, 0)
  paper.note("# identity: arrivals - exits of the joint tallies: at most %d states off by one in each of %d runs (2: the first and last)",
             worst, runs)
end

-- The own map of a list of records: its flux balance at N (stable eps_1,
-- symmetric growth).
local function own_balance(records, N1, N2)
  local f = fit_both(flux.map(records))
  if f.error then return 0 / 0, 0 / 0, f end
  local bal = flux.balance(f.F1, f.F2, N1, N2, { inside = inside_of(f.map) })
  local best = bal.stable_branch()
  return best and best.eps1 or 0, bal.symmetric().growth, f
end

for _, N in ipairs(Ns) do
  local g = byN[N]
  local N1, N2 = g.records[1].N1, g.records[1].N2
  -- the symmetric growth rate of the own map, all runs, +- bootstrap
  local _, growth = own_balance(g.records, N1, N2)
  local growth_err = boot_err(g.records, function(rs) local _, gr = own_balance(rs, N1, N2) return gr end)
  test_row("identity", "growth_sym_own", N, "all", "all", growth, growth_err, 0 / 0, 0 / 0)
  -- eps_1* of one half's own map against the other half's pdf
  for _, hv in ipairs(halves) do
    local fit_idx = half(g, hv[2])
    local test_idx = half(g, function(seed) return not hv[2](seed) end)
    if #fit_idx >= 1 and #test_idx >= 1 then
      local recs, test_runs = pick(g.records, fit_idx), pick(g.results, test_idx)
      local function predict(rs) return (own_balance(rs, N1, N2)) end
      local function measure(rs) return paper.point_summary({ N = N, ratio = ratio, runs = rs }).heavy.star end
      test_row("prediction", "eps1_star_own_map", N, hv[1], hv[1] == "odd" and "even" or "odd",
               measure(test_runs), boot_err(test_runs, measure), predict(recs), boot_err(recs, predict))
    end
  end
end

-- the residence times: one half's own map's chain against the other
-- half's flips (the same h = eps*/2 of all the runs)
for _, N in ipairs(S.flips) do
  local g = byN[N]
  local h = g and star_of[N] / 2 or 0
  if g and h > 0 then
    local N1, N2 = g.records[1].N1, g.records[1].N2
    local rate = cpp_per_time(g)
    local function predict(records)
      local f = fit_both(flux.map(records))
      if f.error then return 0 / 0 end
      return chain_residence((solve(f, records, N1, N2)), N, h, rate)
    end
    for _, hv in ipairs(halves) do
      local fit_idx = half(g, hv[2])
      local test_idx = half(g, function(seed) return not hv[2](seed) end)
      if #fit_idx >= 1 and #test_idx >= 1 then
        local recs, series = pick(g.records, fit_idx), pick(g.series, test_idx)
        local function measure(ss) return (measured_residence(ss, N, h)) end
        test_row("prediction", "residence_own_map", N, hv[1], hv[1] == "odd" and "even" or "odd",
                 measure(series), boot_err(series, measure, 4), predict(recs), boot_err(recs, predict))
      end
    end
  end
end

-- N* of the pooled map of one half (every N) against the measured
-- 725 +- 25 (the first N where eps_1* leaves 0, Figs. 2-4)
for _, hv in ipairs(halves) do
  local recs = {}
  local per = {}
  for _, N in ipairs(Ns) do
    local list = pick(byN[N].records, half(byN[N], hv[2]))
    per[#per + 1] = list
    for _, r in ipairs(list) do recs[#recs + 1] = r end
  end
  if #recs > 0 then
    local f = fit_both(flux.map(recs))
    if not f.error then
      -- its error: the runs resampled within each N
      local pb = {}
      for b = 1, opt.boot do
        local rs = {}
        for _, list in ipairs(per) do for _, r in ipairs(resample(list)) do rs[#rs + 1] = r end end
        local fb = fit_both(flux.map(rs))
        pb[b] = fb.error and 0 / 0 or Nstar_of(fb)
      end
      test_row("prediction", "N_star_pooled_map", 0, hv[1], "Figs_2-4", 725, 25, Nstar_of(f), #recs > #per and sd_of(pb) or 0 / 0)
    end
  end
end

-- The Markov test proper (demon.markov): is the next increment of the
-- series independent of the previous one given the state (a, b)?  The
-- within-state correlation r of successive increments of n = a + b (the
-- direction of eps), of a and of b alone, one sample (a collision per
-- particle) apart, and of the next against the past ten samples' change
-- of n; its null is that of Markov surrogates of the same runs (the
-- empirical chain, opt.surrogates of them).  Model-free: no fitted rate
-- enters, so it tests the picture, not the map.  The series are read once
-- per collision per particle: a chain Markov in (a, b), with collisions
-- at a rate of (a, b), is Markov read in that clock too.
local markov = require "demon.markov"
math.randomseed(20261225)       -- the surrogates' draws: the same every run
local markov_observables = {
  { "markov_r_n_lag1", function(c, q) return c.n1[q] + c.n2[q] end, 1 },
  { "markov_r_heavy_lag1", function(c, q) return c.n1[q] end, 1 },
  { "markov_r_light_lag1", function(c, q) return c.n2[q] end, 1 },
  { "markov_r_n_lag10", function(c, q) return c.n1[q] + c.n2[q] end, 10 },
}
for _, N in ipairs(Ns) do
  local g = byN[N]
  if #g.series > 0 then
    for _, ob in ipairs(markov_observables) do
      local runs = {}
      for i, sr in ipairs(g.series) do
        local c = sr.columns
        local run = { key = {}, x = {} }
        for q = 1, #c.n1 do run.key[q], run.x[q] = c.n1[q] * 1048576 + c.n2[q], ob[2](c, q) end
        runs[i] = run
      end
      local t = markov.test(runs, { lag = ob[3], surrogates = opt.surrogates })
      test_row("prediction", ob[1], N, "Markov", "all", t.r, t.null_sd, t.null_mean, t.null_sd / math.sqrt(t.surrogates))
      paper.note("# Markov test, N = %d, %s: r = %.4f (plain correlation %.4f), Markov surrogates %.4f +- %.4f: z = %+.1f " ..
                 "(%d pairs in %d states, %.1f dead ends a surrogate)", N, ob[1], t.r, t.r_raw, t.null_mean, t.null_sd, t.z,
                 t.pairs, t.states, t.breaks)
    end
    -- finer than a sample: the squared increments per jump of the tallies
    -- (1 for a Markov chain, to its drift within a sample; < 1: jumps
    -- undone within a sample)
    for _, sp in ipairs { { "per_jump_heavy", { 1 } }, { "per_jump_light", { 2 } }, { "per_jump_n", { 1, 2 } } } do
      local runs, jumps = {}, {}
      for i, sr in ipairs(g.series) do
        local c, rec = sr.columns, g.records[i]
        local run = { key = {}, x = {} }
        for q = 1, #c.n1 do
          run.key[q] = 0
          run.x[q] = (sp[2][1] == 1 and c.n1[q] or 0) + ((sp[2][1] == 2 or sp[2][2] == 2) and c.n2[q] or 0)
        end
        local J = 0
        for q = 1, #rec.n1 do
          for _, k in ipairs(sp[2]) do J = J + rec["out_left_" .. k][q] + rec["out_right_" .. k][q] end
        end
        -- the tallies span the run's cpp, the series its samples after the first
        runs[i], jumps[i] = run, J * (#c.n1 - 1) / c.cpp[#c.cpp]
      end
      local j = markov.per_jump(runs, jumps)
      test_row("prediction", sp[1], N, "Markov", "all", j.R, j.err, 1, 0)
      paper.note("# Markov test, N = %d, %s: (dn)^2 per jump R = %.4f +- %s (%d runs; 1 if Markov)", N, sp[1], j.R,
                 cell("%.4f", j.err), #runs)
    end
  end
end

paper.write(opt.out .. "/theory_tests.dat", {
  title = "Identities of the measured tallies and predictions out of sample, m1/m2 = " .. ratio .. "\n" ..
          "kind: identity (true of the runs' own tallies, whatever the dynamics: a reading, not a test) or prediction\n" ..
          "(a map fitted on the runs of one half, odd or even seeds, against what the other half measures);\n" ..
          "errors: bootstrap over runs (" .. opt.boot .. " resamples; the measured residence " .. 4 * opt.boot .. "), of the " ..
          "fitting half for a prediction, of the tested half for a measurement;\n" ..
          "z = (predicted - measured) / the errors combined. N = 0: every N\n" ..
          "tally_unbalance_max: the largest sum over the states of |arrivals - exits| in a run (2 at most: its first and last state)\n" ..
          "growth_sym_own: the own map's symmetric growth rate (> 0: unstable), all runs, +- bootstrap\n" ..
          "markov_r_*: the within-state correlation of successive increments (demon.markov) of n = n1 + n2, n1 or n2, the\n" ..
          "past one over 1 or 10 samples; measured +- the null's sd, predicted: the mean of Markov surrogates of the same\n" ..
          "runs (" .. opt.surrogates .. ") +- its error; fitted_on Markov: no map enters\n" ..
          "per_jump_*: sum over the samples of the squared increment of n1, n2 or n over the jumps the tallies count\n" ..
          "(demon.markov.per_jump; +- the runs' spread: 1 if Markov, < 1 if jumps are undone within a sample)\n" ..
          "nan: no value (no flip in the tested half; no error from a single run)",
  params = paper.common_params { { "mass_ratio", ratio }, { "degree", degree }, { "boot", opt.boot } },
  names = { "kind", "quantity", "N", "fitted_on", "tested_on", "measured", "measured_err", "predicted", "predicted_err", "z" },
  rows = tests })

-- ** The figure ********************************************************************

local fig = paper.figure(opt)
local heavy, light = paper.colours.heavy, paper.colours.light
local pdf_plots = {}
local colour = paper.N_colours(pdf_blocks)
for bi, N in ipairs(pdf_blocks) do
  -- each N's three curves in its colour, the pair of chains named once
  -- (the key says which line is which, the points which N)
  local c = colour(N)
  pdf_plots[#pdf_plots + 1] = string.format(
    "'theory_pdf.dat' index %d u 2:3 w p pt 7 ps 0.6 lc rgb '%s' t 'N = %d measured', " ..
    "'' index %d u 2:4 w l lc rgb '%s' t 'N = %d, chain, own map', '' index %d u 2:5 w l dt 2 lc rgb '%s' t 'N = %d, chain, pooled map'",
    bi - 1, c, N, bi - 1, c, N, bi - 1, c, N)
end
local function col(rows, k) return paper.column(rows, k) end
-- Panel (c): what has a value.  A run without a flip has no measured
-- residence (its mean is inf, its error nan): the point is left out and
-- the panel says so; the chains' predictions are drawn when they have a
-- value.  The ranges are set from the N and the values, never autoscaled
-- on one point (gnuplot warns of an empty range, and a panel with
-- nothing to plot would span -10 .. 10).
local measured = {}
local flip_elements, ys, fNs = {}, {}, {}
for _, r in ipairs(flip_rows) do
  fNs[#fNs + 1] = r[1]
  measured[#measured + 1] = r[4] > 0 and r[6] or 0 / 0
  for _, k in ipairs { 6, 8, 9 } do
    if finite(r[k]) and r[k] > 0 and (k ~= 6 or r[4] > 0) then ys[#ys + 1] = r[k] end
  end
end
if paper.any_finite(measured) then
  flip_elements[#flip_elements + 1] = "'theory_flips.dat' " .. paper.errors_using(1, 6, 7, col(flip_rows, 7), "yerrorbars") ..
                                      " pt 7 lc rgb '#333333' t 'measured'"
end
if paper.any_finite(col(flip_rows, 8)) then
  flip_elements[#flip_elements + 1] = "'theory_flips.dat' u 1:8 w p pt 6 ps 1.5 lc rgb '" .. heavy .. "' t 'chain, own map'"
end
if paper.any_finite(col(flip_rows, 9)) then
  flip_elements[#flip_elements + 1] = "'theory_flips.dat' u 1:9 w p pt 4 ps 1.5 lc rgb '" .. light .. "' t 'chain, pooled map'"
end
local xlo, xhi = 0, 1
if #fNs > 0 then
  xlo, xhi = math.min(table.unpack(fNs)), math.max(table.unpack(fNs))
  local pad = math.max(50, 0.1 * (xhi - xlo))
  xlo, xhi = xlo - pad, xhi + pad
end
local flip_range = string.format("set xrange [%g:%g]; ", xlo, xhi)
if #ys > 0 then
  flip_range = flip_range .. string.format("set logscale y; set yrange [%g:%g]", math.min(table.unpack(ys)) / 2,
                                           math.max(table.unpack(ys)) * 2)
else
  flip_range = flip_range .. "unset logscale y; set yrange [0:1]"
end
if not paper.any_finite(measured) then
  flip_range = flip_range .. "; set label 1 'no flip seen in these runs' at graph 0.5, 0.5 center"
end
-- Panel (a): a curve of the key only where it has values (the pooled
-- map's flux balance may find no asymmetric branch in reach: all nan).
local panel_a = {}
local function add_a(file, rows, k, fmt, ...)
  if paper.any_finite(col(rows, k)) then panel_a[#panel_a + 1] = string.format("'%s' " .. fmt, file, ...) end
end
add_a("theory_bifurcation.dat", bif, 3, "u 1:3 w l lc rgb '%s' t 'ε_1^*, flux balance, pooled map'", heavy)
add_a("theory_bifurcation.dat", bif, 4, "u 1:4 w l lc rgb '%s' t 'ε_2^*, flux balance, pooled map'", light)
add_a("theory_points.dat", point_rows, 2, "%s pt 7 lc rgb '%s' t 'ε_1^* measured'",
      paper.errors_using(1, 2, 3, col(point_rows, 3), "yerrorbars"), heavy)
add_a("theory_points.dat", point_rows, 4, "%s pt 5 lc rgb '%s' t 'ε_2^* measured'",
      paper.errors_using(1, 4, 5, col(point_rows, 5), "yerrorbars"), light)
add_a("theory_points.dat", point_rows, 8, "u 1:8 w p pt 6 ps 1.5 lc rgb '%s' t 'ε_1^*, flux balance, own map'", heavy)
add_a("theory_points.dat", point_rows, 9, "u 1:9 w p pt 4 ps 1.5 lc rgb '%s' t 'ε_2^*, flux balance, own map'", light)
if #panel_a == 0 then panel_a[1] = "-1 notitle" end

local flip_plot = #flip_elements > 0 and table.concat(flip_elements, ", \\\n     ") or "-1 notitle"
flip_plot = flip_plot .. "\nunset label 1"

fig:draw("theory.gp", fig:head("theory.png", 1500, 500) .. string.format([[
set multiplot layout 1,3 title "%s"
set title "(a) %s"
set xlabel "N (grains)"; set ylabel "ε_i^*"; set key top left font ",9"; set yrange [0:0.5]
plot %s
set title "(b) %s"
set xlabel "ε"; set ylabel "pdf of ε"; set yrange [0:*]; set key top right font ",8"
plot %s
set title "(c) %s"
set xlabel "N (grains)"; set ylabel "mean residence (collisions per particle)"
%s; set key top left font ",9"
plot %s
unset multiplot
]], fig:title(string.format("Predicting the demon from its flux map (demon, %s): m_1/m_2 = %g, α = 0.9", opt.mode, ratio),
              string.format("the flux map's predictions, m_1/m_2 = %g", ratio)),
    fig:title("bifurcation diagram: measured and predicted ε_i^*", "ε_i^* against N"),
    table.concat(panel_a, ", \\\n     "),
    fig:title("pdf of ε: measured and the chain's stationary law", "pdf of ε"),
    table.concat(pdf_plots, ", \\\n     "),
    fig:title("mean residence in an asymmetric state", "residence times"),
    flip_range, flip_plot))

-- ** Summary on standard output ******************************************************

paper.note("# theory (%s): m1/m2 = %g, map degree %d; N* of the pooled map's flux balance = %s",
           opt.mode, ratio, degree, cell("%.0f", Nstar_pooled))
paper.note("#    N   eps1* meas  det(own)  chain(own) chain(pooled) | eps2* meas  det(own)  chain(own) chain(pooled)")
for _, r in ipairs(point_rows) do
  paper.note("%6d   %8s  %8s  %8s  %8s      | %8s  %8s  %8s  %8s", r[1], cell("%.3f", r[2]), cell("%.3f", r[8]),
             cell("%.3f", r[10]), cell("%.3f", r[15]), cell("%.3f", r[4]), cell("%.3f", r[9]), cell("%.3f", r[11]),
             cell("%.3f", r[16]))
end
paper.note("#    (-: no value at this N%s)", S.chains and
           " (this mode computes the chains at N = " .. table.concat(S.chains, ", ") .. " only)" or "")
for _, r in ipairs(flip_rows) do
  local chains = string.format("chain own map %s, pooled map %s", cell("%.3g", r[8]), cell("%.3g", r[9]))
  if r[4] > 0 then
    paper.note("# N = %d: residence measured %.3g +- %s (%d flips), %s", r[1], r[6], cell("%.2g", r[7]), r[4], chains)
  else
    paper.note("# N = %d: residence measured: no flip seen in %.0f collisions per particle (eps* = %.3f), %s",
               r[1], r[5], r[2], chains)
  end
end
paper.note("# identities (readings of the runs' own tallies) and predictions (fitted on one half of the seeds, tested on the other):")
paper.note("#  kind        quantity               N  fitted->tested   measured            predicted           z")
for _, r in ipairs(tests) do
  paper.note("#  %-10s  %-20s %5s  %-5s -> %-8s %-19s %-19s %s", r[1], r[2], r[3] > 0 and tostring(r[3]) or "all", r[4], r[5],
             cell("%.4g", r[6]) .. " +- " .. cell("%.2g", r[7]), cell("%.4g", r[8]) .. " +- " .. cell("%.2g", r[9]),
             cell("%+.1f", r[10]))
end
paper.finish(opt, t0, { "theory_fits.dat", "theory_bifurcation.dat", "theory_points.dat", "theory_pdf.dat",
                        "theory_flips.dat", "theory_tests.dat", fig:name("theory.gp"), fig:name("theory.png") })
