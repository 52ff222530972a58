-- SPDX-License-Identifier: GPL-3.0-or-later
-- flux.lua — beyond the paper: the flux function of Eggers' picture,
-- measured.  A grain leaves a compartment through the opening at a rate
-- F(n) that depends on how many grains n the compartment holds; with the
-- right compartment holding N - n, the population of the left one drifts
-- as dn/dt = D(n) = F(N - n) - F(n).  The symmetric state n = N/2 is
-- unstable when F decreases there (F'(N/2) < 0), and the stable zeros of
-- D are the asymmetric states.  Eggers derived F for effusion through a
-- small hole; here the opening is 60% of the height and F is measured:
-- the engine tallies exactly, for every population n, the time the
-- compartment held n grains and the grains (of each species) that left it
-- meanwhile (sim:flux).  These are the runs of Figs. 2-4 (point.lua).
--
--   demon scenarios/paper/flux.lua [quick|smoke] [OUTDIR] [runs=DIR] [jobs=K] [seeds=S]
--
--   full : point.lua runs N = 200..1600 step 200 and 700, 750, 900, m1/m2 = 2, 3, 5, 4 seeds, 2e4
--          collisions per particle (the runs of fig2 when runs= is the same folder;
--          else about 50 min of one core).
--   quick: N = 200..1200, m1/m2 = 3, 1 seed, 2000 coll./particle: about 15 s.
--   smoke: a few seconds.
-- F is pooled over both compartments (a compartment holding n, left or
-- right) and over the seeds, and smoothed over populations with a Gaussian
-- of width sqrt(N)/4 (the kernel of eps*, in populations).  Note that
-- within one run the counting identity out_left(n) = out_right(n-1) +- 1
-- (every step down from n is matched by a step up) makes the stable zeros
-- of D the maxima of the pdf of that run: the flux balance and the pdf
-- are two readings of the same record.  What the flux adds is the shape of
-- F, and how it changes with N.
-- Writes flux_F.dat, flux_bifurcation.dat, flux.gp, flux.png.

local paper = require "demon.paper"
local analysis = require "demon.analysis"
local columns = require "demon.columns"
local t0 = paper.clock()
local opt = paper.runs_options(arg, {
  about = "Beyond the paper: the flux function F(n) of Eggers' picture, measured from the runs of Figs. 2-4.",
  modes = { full = "the runs of fig2 when runs= is the same folder; else about 50 min of one core",
            quick = "about 15 s of one core", smoke = "a few seconds" },
})
local sets = {
  full  = { Ns = { 200, 400, 600, 700, 750, 800, 900, 1000, 1200, 1400, 1600 }, ratios = { 2, 3, 5 } },
  quick = { Ns = { 200, 400, 600, 800, 1000, 1200 }, ratios = { 3 } },
  smoke = { Ns = { 40, 80 }, ratios = { 3 } },
}
local S = sets[opt.mode]
paper.sweep_points(opt, opt.runs, S.Ns, S.ratios, opt.seeds, arg)
local wantN, wantR = {}, {}
for _, N in ipairs(S.Ns) do wantN[N] = true end
for _, r in ipairs(S.ratios) do wantR[r] = true end
local groups = paper.point_runs(opt.runs, function(v) return wantN[v.N] and wantR[v.ratio] and v.seed <= opt.seeds end)

-- Tallies of one compartment of population n = 0..N, pooled over both
-- compartments and over the runs in list: time[n], out[n], heavy[n], light[n].
local function tallies(list, N)
  local T = { time = {}, out = {}, heavy = {}, light = {} }
  for n = 0, N do T.time[n], T.out[n], T.heavy[n], T.light[n] = 0, 0, 0, 0 end
  for _, t in ipairs(list) do
    local c = t.columns
    for n = 0, N do
      local m = N - n                         -- the right compartment holds N - n
      T.time[n] = T.time[n] + c.time[n + 1]
      T.time[m] = T.time[m] + c.time[n + 1]
      T.out[n] = T.out[n] + c.out_left[n + 1]
      T.out[m] = T.out[m] + c.out_right[n + 1]
      T.heavy[n] = T.heavy[n] + c.out_left_heavy[n + 1]
      T.heavy[m] = T.heavy[m] + c.out_right_heavy[n + 1]
      T.light[n] = T.light[n] + c.out_left_light[n + 1]
      T.light[m] = T.light[m] + c.out_right_light[n + 1]
    end
  end
  return T
end

-- F smoothed over populations: sum_k K(n - k) out(k) / sum_k K(n - k) time(k).
local function smooth(T, key, N, b)
  local F, W = {}, {}
  local total = 0
  for n = 0, N do total = total + T.time[n] end
  for n = 0, N do
    local so, st = 0, 0
    for k = math.max(0, n - math.ceil(4 * b)), math.min(N, n + math.ceil(4 * b)) do
      local w = math.exp(-0.5 * ((n - k) / b) ^ 2)
      so, st = so + w * T[key][k], st + w * T.time[k]
    end
    F[n] = st > 0 and so / st or 0 / 0
    W[n] = st / total                          -- the share of time near n
  end
  return F, W
end

-- The drift D(n) = F(N - n) - F(n), its stable zero with n < N/2 (eps > 0)
-- where the statistics exist, and the slope of F at N/2 relative to F.
local function balance(F, W, N)
  local D = {}
  for n = 0, N do D[n] = F[N - n] - F[n] end
  -- only where the system spends time: populations whose (smoothed) share
  -- of time is below 1% of the most visited one carry too few crossings
  local wmax = 0
  for n = 0, N do if W[n] > wmax then wmax = W[n] end end
  local floor = 0.01 * wmax
  -- going down from n = N/2, a stable zero is where D turns from < 0 (the
  -- population is pushed further down) to >= 0 (pushed back up).  Where
  -- D is nearly flat (at the threshold) noise makes several; the one
  -- reported is the most visited, the place of the pdf's maximum.
  local eps_flux, best = 0, -1
  for n = math.floor(N / 2) - 1, 1, -1 do
    if W[n] > floor and W[n - 1] > floor and D[n] == D[n] and D[n - 1] == D[n - 1] then
      if D[n] < 0 and D[n - 1] >= 0 and W[n] > best then
        local z = n - 1 + D[n - 1] / (D[n - 1] - D[n])
        eps_flux, best = analysis.asymmetry_of(N, z), W[n]
      end
    end
  end
  -- the slope at N/2, over +-sqrt(N)/2 populations, where the symmetric
  -- state is visited (10% of the most visited population; NaN if it is
  -- not, as above the transition)
  local h = math.max(1, math.floor(math.sqrt(N) / 2 + 0.5))
  local c = N // 2
  local lo, hi = math.max(0, c - h), math.min(N, c + h)
  if W[lo] < 10 * floor or W[hi] < 10 * floor then return D, eps_flux, 0 / 0 end
  local slope = (F[hi] - F[lo]) / (hi - lo)
  return D, eps_flux, slope * N / F[c]
end

local out = columns.open(opt.out .. "/flux_F.dat", {
  title = "The flux function: rate at which grains leave a compartment holding n (pooled over both\n" ..
          "compartments and the seeds), one block per (mass ratio, N); F in units of v0/sigma.\n" ..
          "F_smooth: smoothed over populations (Gaussian of width sqrt(N)/4); D = F(N-n) - F(n) (smoothed): the drift of n;\n" ..
          "pdf_sym: the pdf of eps from the samples, symmetrised; pdf_smooth: from the exact times, smoothed like F\n" ..
          "nan: no value (F at a population never held)",
  params = paper.common_params { { "seeds", opt.seeds }, { "runs", opt.runs } },
  names = { "ratio", "N", "n", "eps", "time_share", "F", "F_smooth", "F_heavy", "F_light", "D", "pdf_sym", "pdf_smooth" } })
local bif = {}
local blocks = {}
for _, g in ipairs(groups) do
  local N = g.N
  local T = tallies(g.runs, N)
  local b = math.max(0.5, math.sqrt(N) / 4)
  local F, W = smooth(T, "out", N, b)
  local Fh = smooth(T, "heavy", N, b)
  local Fl = smooth(T, "light", N, b)
  local D, eps_flux, rel_slope = balance(F, W, N)
  -- the measured pdf and its eps*, from the same runs
  local s = paper.point_summary(g)
  local d = s.total.pool
  local x, p = analysis.pdf(d)
  local pe = {}
  local function key(v) return string.format("%.9f", v + 0.0) end      -- -0 and 0 alike
  for i, v in ipairs(x) do pe[key(v)] = p[i] end
  -- jackknife of the relative slope over runs
  local slopes = {}
  if #g.runs > 1 then
    for k = 1, #g.runs do
      local rest = {}
      for i, t in ipairs(g.runs) do if i ~= k then rest[#rest + 1] = t end end
      local Tk = tallies(rest, N)
      local Fk, Wk = smooth(Tk, "out", N, b)
      local _, _, sk = balance(Fk, Wk, N)
      slopes[k] = sk
    end
  end
  local serr = 0 / 0
  if #slopes > 1 then
    local m = 0
    for _, v in ipairs(slopes) do m = m + v / #slopes end
    local v2 = 0
    for _, v in ipairs(slopes) do v2 = v2 + (v - m) ^ 2 end
    serr = math.sqrt((#slopes - 1) / #slopes * v2)
  end
  local total = 0
  for n = 0, N do total = total + T.time[n] end
  for n = 0, N do
    local e = analysis.asymmetry_of(N, n)
    local sym = ((pe[key(e)] or 0) + (pe[key(-e)] or 0)) / 2
    out:row { g.ratio, N, n, e, T.time[n] / total, T.time[n] > 0 and T.out[n] / T.time[n] or 0 / 0,
              F[n], Fh[n], Fl[n], D[n], sym, N * (W[n] + W[N - n]) / 2 / (math.sqrt(2 * math.pi) * b) }
  end
  out:blank(); out:blank()
  blocks[#blocks + 1] = { ratio = g.ratio, N = N }
  bif[#bif + 1] = { g.ratio, N, rel_slope, serr, eps_flux, s.total.star, s.total.star_err, s.heavy.star }
end
out:close()
paper.write(opt.out .. "/flux_bifurcation.dat", {
  title = "The bifurcation from the flux balance next to the pdf\n" ..
          "rel_slope = (N/F) dF/dn at n = N/2 (the symmetric state is unstable when < 0, Eggers' criterion); " ..
          "eps_flux = the most visited stable zero of D = F(N-n) - F(n) with eps > 0 (0: none); eps_star = eps* of the pooled pdf\n" ..
          "nan: no value (an error from a single run; a slope at a state never held)",
  params = paper.common_params { { "seeds", opt.seeds }, { "runs", opt.runs } },
  names = { "ratio", "N", "rel_slope", "rel_slope_err", "eps_flux", "eps_star", "eps_star_err", "eps_star_heavy" },
  rows = bif })

print(string.format("# flux function (%s): %d seed(s)", opt.mode, opt.seeds))
print("# m1/m2     N  (N/F) F'(N/2)   eps (flux)  eps* (pdf)")
local nstar = {}
local prev = {}
for _, r in ipairs(bif) do
  local slope = r[3] ~= r[3] and "  (N/2 hardly visited)"
                or r[4] == r[4] and string.format("%8.3f +- %-6.3f", r[3], r[4])
                or string.format("%8.3f +- ?     ", r[3])
  print(string.format("%8g %5d %s %8.4f %10.4f", r[1], r[2], slope, r[5], r[6]))
  local q = r[1]
  if r[3] < 0 and prev[q] and prev[q][3] >= 0 and not nstar[q] then
    -- linear interpolation of the zero of the slope
    local N1, s1, N2, s2 = prev[q][2], prev[q][3], r[2], r[3]
    nstar[q] = N1 + (N2 - N1) * s1 / (s1 - s2)
  end
  prev[q] = r
end
for _, q in ipairs(S.ratios) do
  if nstar[q] then paper.note("# m1/m2 = %g: F'(N/2) changes sign at N* ~ %.0f (flux criterion)", q, nstar[q])
  else paper.note("# m1/m2 = %g: no change of sign of F'(N/2) in this range", q) end
end

-- the figure: ratio 3 (or the first) in panels (a)-(c), every ratio in (d)
local main = 3
local have3 = false
for _, b in ipairs(blocks) do if b.ratio == 3 then have3 = true end end
if not have3 and blocks[1] then main = blocks[1].ratio end
local pa, pb, pc, pd = {}, {}, {}, {}
local mainNs = {}
for _, bl in ipairs(blocks) do if bl.ratio == main then mainNs[#mainNs + 1] = bl.N end end
local colour = paper.N_colours(mainNs)   -- an N in one colour in (a), (b) and (c)
for i, bl in ipairs(blocks) do
  if bl.ratio == main then
    local c = colour(bl.N)
    pa[#pa + 1] = string.format("'flux_F.dat' index %d u 3:($5 > 1e-4 ? $7 : 1/0) w l lw 1.5 lc rgb '%s' t 'N = %d'",
                                i - 1, c, bl.N)
    pb[#pb + 1] = string.format("'flux_F.dat' index %d u 4:($5 > 1e-4 ? $10 : 1/0) w l lw 1.5 lc rgb '%s' t 'N = %d'",
                                i - 1, c, bl.N)
    pc[#pc + 1] = string.format("'flux_F.dat' index %d u 4:12 w l lw 1.5 lc rgb '%s' t 'N = %d'", i - 1, c, bl.N)
  end
end
local colours = { "#1f77b4", "#d62728", "#2ca02c" }
local k = 0
for _, q in ipairs(S.ratios) do
  k = k + 1
  local c = colours[(k - 1) % #colours + 1]
  local errs = {}                                -- eps* errors of this ratio: bars only if any exists
  for _, r in ipairs(bif) do if r[1] == q then errs[#errs + 1] = r[7] end end
  local x = string.format("($1 == %g ? $2 : 1/0)", q)
  pd[#pd + 1] = string.format("'flux_bifurcation.dat' u %s:5 w lp pt 7 lc rgb '%s' t 'flux balance, m_1/m_2 = %g', " ..
                              "'' %s pt 6 dt 2 lc rgb '%s' t 'ε^* of the pdf, m_1/m_2 = %g'", x, c, q,
                              paper.errors_using(x, 6, 7, errs), c, q)
end
-- (d) from 0 up; when every ε is 0 (no transition in reach) the range is
-- given, as an autoscaled constant has none
local eps_max = 0
for _, r in ipairs(bif) do eps_max = math.max(eps_max, r[5], r[6]) end
local d_range = eps_max > 0 and "[0:*]" or "[0:0.5]"
local fig = paper.figure(opt)
fig:draw("flux.gp", fig:head("flux.png", 1300, 1000) .. string.format([[
set multiplot layout 2,2 title "%s"
set key top left font ",8"
set title "(a) %s"
set xlabel "n (grains in the compartment)"; set ylabel "F (v_0/σ)"
plot %s
set title "(b) %s"
set xlabel "ε = (N − 2n)/(2N)"; set ylabel "D (v_0/σ)"; set xrange [-0.5:0.5]
set arrow 1 from -0.5, 0 to 0.5, 0 nohead dt 2
plot %s
unset arrow 1
set title "(c) %s"
set ylabel "p(ε)"
plot %s
set title "(d) %s"
set xrange [*:*]; set xlabel "N (grains)"; set ylabel "ε_{flux}, ε^*"; set yrange %s
plot %s
unset multiplot
]], fig:title(string.format("The flux function (demon, %s): grains leaving a compartment of n grains, α = 0.9", opt.mode),
              "the flux function"),
    fig:title(string.format("F(n), m_1/m_2 = %g: one curve per N (effusion would give a single F)", main),
              string.format("F(n), m_1/m_2 = %g", main)), table.concat(pa, ", \\\n     "),
    fig:title("drift D = F(N−n) − F(n) of the left population", "drift D = F(N−n) − F(n)"), table.concat(pb, ", \\\n     "),
    fig:title("the measured pdf of ε (symmetrised, smoothed like F), same runs", "pdf of ε"), table.concat(pc, ", \\\n     "),
    fig:title("bifurcation: stable zero ε_{flux} of D and ε^* of the pdf", "bifurcation"), d_range,
    table.concat(pd, ", \\\n     ")))
paper.finish(opt, t0, { "flux_F.dat", "flux_bifurcation.dat", fig:name("flux.gp"), fig:name("flux.png") })
