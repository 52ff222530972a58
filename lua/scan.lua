-- SPDX-License-Identifier: GPL-3.0-or-later
-- scan.lua — the demon's asymmetry against N, one curve for each value of
-- a parameter (the plates' friction, the grains' roughness, ...), and
-- where each curve's symmetry breaks: what scenarios/slab.lua and
-- scenarios/rough.lua share.
--
--   local scan = require "demon.scan"
--   scan.run {
--     opt = opt,                 -- paper.options(...): seeds, cpp, warm, level, boot, out, mode, size
--     name = "slab",             -- the files: slab_runs.dat, slab.dat, slab_star.dat, slab.gp, slab.png
--     values = { 0, 0.2 }, Ns = { 300, 700 },
--     symbol = "Γ", label = "Γ = γ L / v_0",   -- the parameter in the figure
--     make = function(value, N, seed) return sim end,   -- one run's system
--     extra = { name = "drag_share", what = "...", measure = function(sim, t0, t1) return x end },
--     title = "...", about = "...",           -- the figure's and the files' titles
--   }
--
-- Each run: opt.warm collisions per particle, then opt.cpp more with
-- <|eps|> sampled every one, and the extra column (from the sim at the end
-- and the totals at the start and the end of the measure).  N*(value) is where <|eps|> first
-- rises through opt.level, linear between the N of the scan; its error a
-- bootstrap over the runs (resampled within each N), seeded by the value
-- so that a curve's error does not depend on the others run with it.
-- Returns the rows of N* (value, N*, err, crossed, resamples).

local paper = require "demon.paper"

local M = {}

local function mean(list, k)
  local m = 0
  for _, r in ipairs(list) do m = m + r[k] end
  return m / #list
end

local analysis = require "demon.analysis"
local sd, resample = analysis.finite_sd, analysis.resample

-- The first N where the curve rises through the level, linear between its
-- neighbours; nan when it does not within the scan.
local function crossing(points, level)
  local kept = {}                               -- the N where the gas lived
  for _, p in ipairs(points) do if p[2] == p[2] then kept[#kept + 1] = p end end
  points = kept
  for q = 2, #points do
    local a, b = points[q - 1], points[q]
    if a[2] < level and b[2] >= level then return a[1] + (b[1] - a[1]) * (level - a[2]) / (b[2] - a[2]) end
  end
  return 0 / 0
end

-- One run: { value, N, seed, eps_abs, extra, samples }.  A gas that comes
-- to rest (strong friction: no grain reaches a plate any more) has no
-- asymmetry to measure: nan, and the run says so.
local function one_run(spec, value, N, seed)
  local opt = spec.opt
  local sim = spec.make(value, N, seed)
  local sum, samples, t0 = 0, 0, nil
  local ok, err = pcall(function()
    sim:run { per_particle = opt.warm }
    t0 = sim:totals()
    sim:run { per_particle = opt.cpp, every = 1, call = function(s)
      sum, samples = sum + math.abs(s:asymmetry()), samples + 1
    end }
  end)
  if not ok then
    if not tostring(err):find("no event will ever happen", 1, true) then error(err, 0) end
    print(string.format("  (%s = %g, N = %d, seed %d: the gas came to rest after %g collisions per particle)",
                        spec.symbol_ascii, value, N, seed, sim:per_particle()))
    sim:close()
    return { value, N, seed, 0 / 0, 0 / 0, samples }
  end
  local row = { value, N, seed, sum / samples, spec.extra.measure(sim, t0, sim:totals()), samples }
  sim:close()
  return row
end

-- A number as the files write it, nan as "nan" (not C's "-nan").
local function number(x) return x == x and string.format("%.6g", x) or "nan" end

-- The curves' file: one block per value, two blank lines between (gnuplot's index).
local function write_blocks(path, spec, params, rows)
  local f = assert(io.open(path, "w"))
  f:write("# " .. spec.about .. ": <|eps|> against N, one block per " .. spec.symbol_ascii .. "\n")
  f:write("# (gnuplot: index k is the k-th value); eps_err = the scatter over seeds / sqrt(seeds)\n")
  f:write("# nan: one seed (eps_err), or a gas that came to rest (eps_abs: every grain stopped short of the plates)\n")
  for _, kv in ipairs(params) do f:write(string.format("# %s = %s\n", kv[1], tostring(kv[2]))) end
  f:write("# " .. spec.symbol_ascii .. " N eps_abs eps_err " .. spec.extra.name .. "\n")
  for k, block in ipairs(rows) do
    if k > 1 then f:write("\n\n") end
    for _, r in ipairs(block) do
      f:write(string.format("%.6g %d %s %s %s\n", r[1], r[2], number(r[3]), number(r[4]), number(r[5])))
    end
  end
  f:close()
end

local colours = { "#440154", "#3b528b", "#21918c", "#5ec962", "#b5a800", "#e8590c", "#c2255c" }

local function draw(spec, curves_rows, star_rows)
  local opt, name = spec.opt, spec.name
  local fig = paper.figure(opt)
  local curves = {}
  for k, block in ipairs(curves_rows) do
    if paper.any_finite(paper.column(block, 3)) then   -- a curve whose gas lived somewhere
      curves[#curves + 1] = string.format("'%s.dat' index %d %s pt 7 lc rgb '%s' t '%s = %g'", name, k - 1,
                                        paper.errors_using(2, 3, 4, paper.column(block, 4)),
                                          colours[(k - 1) % #colours + 1], spec.symbol, block[1][1])
    end
  end
  if #curves == 0 then curves[1] = "[0:1] [0:1] NaN t 'every gas came to rest'" end
  local star_plot = paper.any_finite(paper.column(star_rows, 2))
      and string.format("'%s_star.dat' %s pt 7 lc rgb '#3b528b' t 'N^* (<|ε|> = %g)'", name,
                        paper.errors_using(1, 2, 3, paper.column(star_rows, 3)), opt.level)
      or "[0:1] [0:1] NaN t 'no crossing in the scan'"   -- ranges of its own: no point to scale by
  fig:draw(name .. ".gp", fig:head(name .. ".png", 1100, 450) .. string.format([[
set multiplot layout 1,2 title "%s"
set title "(a) the asymmetry against N, at fixed %s"
set xlabel "N (grains)"; set ylabel "<|ε|>"; set yrange [0:*]; set key top left font ",9"
set arrow 1 from graph 0, first %g to graph 1, first %g nohead dt 2
plot %s
unset arrow 1
set title "(b) where the symmetry breaks"
set xlabel "%s"; set ylabel "N^*"; set yrange [0:*]; set key top right
plot %s
unset multiplot
]], fig:title(string.format("%s (demon, %s)", spec.title, opt.mode), spec.title), spec.symbol,
      opt.level, opt.level, table.concat(curves, ", \\\n     "), spec.label, star_plot))
  return { fig:name(name .. ".gp"), fig:name(name .. ".png") }
end

-- The command line of a scan: the keys every scan has (ratio, seeds, cpp,
-- warm, level, boot), the script's list of values (values = { name, by
-- mode, what, kind }) and Ns (by mode); paper.options reads it.
local args = require "demon.args"
function M.options(arg, spec)
  local keys = {
    { "ratio", 3, "the mass ratio m1/m2", args.positive },
    { "seeds", { full = 3, quick = 1, smoke = 1 }, "runs at each N and value", args.whole(1) },
    { "cpp", { full = 3000, quick = 800, smoke = 40 }, "collisions per particle measured in each run", args.positive },
    { "warm", { full = 500, quick = 200, smoke = 20 }, "collisions per particle before measuring", args.nonnegative },
    { "level", 0.15, "N* is where <|eps|> rises through this", args.fraction },
    { "boot", { full = 400, quick = 50, smoke = 10 }, "bootstrap resamples for the errors of N*", args.whole(10) },
    spec.values,
    { "Ns", spec.Ns, "the numbers of grains of each curve", args.list(args.whole(2)) },
  }
  return paper.options(arg, { about = spec.about, modes = spec.modes, keys = keys })
end

function M.run(spec)
  local opt, t0 = spec.opt, paper.clock()
  spec.symbol_ascii = spec.symbol_ascii or "value"
  print(string.format("# %s (%s): %d seed(s), %g collisions per particle after %g", spec.name, opt.mode,
                      opt.seeds, opt.cpp, opt.warm))
  print(string.format("#  %8s      N   seed   <|eps|>   %s", spec.symbol_ascii, spec.extra.name))
  local run_rows, by = {}, {}
  for _, value in ipairs(spec.values) do
    by[value] = {}
    for _, N in ipairs(spec.Ns) do
      by[value][N] = {}
      for seed = 1, opt.seeds do
        local r = one_run(spec, value, N, seed)
        run_rows[#run_rows + 1] = r
        table.insert(by[value][N], r)
        print(r[4] == r[4] and string.format("  %9.4g  %5d  %5d   %7.4f   %7.4f", value, N, seed, r[4], r[5])
              or string.format("  %9.4g  %5d  %5d   (at rest)", value, N, seed))
      end
    end
  end
  local curves_rows, star_rows = {}, {}
  for _, value in ipairs(spec.values) do
    local block, points = {}, {}
    for _, N in ipairs(spec.Ns) do
      local list, eps = by[value][N], {}
      for i, r in ipairs(list) do eps[i] = r[4] end
      block[#block + 1] = { value, N, mean(list, 4), sd(eps) / math.sqrt(#list), mean(list, 5) }
      points[#points + 1] = { N, mean(list, 4) }
    end
    curves_rows[#curves_rows + 1] = block
    local boots = {}
    math.randomseed(2025, math.floor(value * 1e6 + 0.5))
    for b = 1, opt.boot do
      local p = {}
      for i, N in ipairs(spec.Ns) do p[i] = { N, mean(resample(by[value][N]), 4) } end
      boots[b] = crossing(p, opt.level)
    end
    local err, crossed = sd(boots)
    star_rows[#star_rows + 1] = { value, crossing(points, opt.level), opt.seeds > 1 and err or 0 / 0, crossed, opt.boot }
  end
  local params = paper.common_params { { "mass_ratio", opt.ratio }, { "seeds", opt.seeds }, { "cpp", opt.cpp },
                                       { "warm", opt.warm }, { "level", opt.level } }
  paper.write(opt.out .. "/" .. spec.name .. "_runs.dat", {
    title = spec.about .. ": one row per run;\neps_abs = <|eps|> sampled every collision per particle; " ..
            spec.extra.name .. " = " .. spec.extra.what .. "\nnan: a gas that came to rest (every grain stopped short of the plates)",
    params = params, names = { spec.symbol_ascii, "N", "seed", "eps_abs", spec.extra.name, "samples" }, rows = run_rows })
  write_blocks(opt.out .. "/" .. spec.name .. ".dat", spec, params, curves_rows)
  paper.write(opt.out .. "/" .. spec.name .. "_star.dat", {
    title = "N* against " .. spec.symbol_ascii .. " (" .. spec.about .. "): where <|eps|> rises through the level;\n" ..
            "err = bootstrap over the runs (nan: one seed); crossed = resamples with a crossing in the scan",
    params = params, names = { spec.symbol_ascii, "N_star", "err", "crossed", "resamples" }, rows = star_rows })
  local function shown(v, fmt) return v == v and string.format(fmt, v) or "-" end
  print(string.format("#  %8s     N*        err   (where <|eps|> rises through %g)", spec.symbol_ascii, opt.level))
  for _, r in ipairs(star_rows) do
    print(string.format("  %9.4g  %7s  %7s", r[1], shown(r[2], "%.0f"), shown(r[3], "%.0f")))
  end
  local files = { spec.name .. "_runs.dat", spec.name .. ".dat", spec.name .. "_star.dat" }
  for _, f in ipairs(draw(spec, curves_rows, star_rows)) do files[#files + 1] = f end
  paper.finish(opt, t0, files)
  return star_rows
end

return M
