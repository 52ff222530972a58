-- SPDX-License-Identifier: GPL-3.0-or-later
-- gravity_report.lua — what the gravity scenarios share around the physics:
-- their command line, their output folder and their gnuplot figures.
--
--   local report = require "demon.gravity_report"
--   local opt = report.options(arg, "eggers", { about =, modes = { full = COST, ... } })
--     --> { quick =, smoke =, outdir =, seed = }
--   local opt = report.options(arg, "compartments", { ..., words = { ring = MEANING } })  -- and opt.ring
--   local opt = report.options(arg, "bidisperse", { ..., keys = { { "large", 33, ... } } })  -- opt.large
--   report.folder(opt.outdir)                    -- made if need be
--   report.figure(opt.outdir, "eggers.gp", script) --> true when the PNGs were drawn
--
-- The command line is demon.args's, the figure runner lua/figure.lua's,
-- both shared with the paper's scripts.
-- Command line of every scenario:  demon scenarios/NAME.lua [quick|smoke] [seed=N] [OUTDIR]
-- (OUTDIR defaults to out/NAME), the scenario's own words and keys, as it
-- declares them (demon.args; --help lists them).
-- quick: under a minute, the shape of the results; smoke: a few seconds,
-- only that the script runs and writes its files (the tests use it).
-- Data files themselves are written with demon.columns (a `#` header with
-- every parameter, the seed and the version; written whole or not at all).

local args = require "demon.args"
local figure = require "demon.figure"

local M = {}

-- The command line (demon.args, the figure scripts' grammar) of the
-- scenario `name`, declared by spec (about, modes with their cost, words,
-- its own keys; seed=N added): { quick, smoke, seed, outdir, mode }, its
-- words true when given, its keys' values.
function M.options(arg, name, spec)
  local full = {}
  for k, v in pairs(spec) do full[k] = v end
  full.keys = { { "seed", 1, "the seed of the first run", args.whole(0) } }
  for _, e in ipairs(spec.keys or {}) do full.keys[#full.keys + 1] = e end
  full.folder = "out/" .. name
  local o = args.parse(arg, full)
  o.quick = o.mode ~= "full"
  o.smoke = o.mode == "smoke" or nil
  o.outdir = o.out
  return o
end

-- Make the folder (and its parents).  Files already there with the names
-- a scenario writes are replaced; say so rather than do it silently.
function M.folder(dir)
  local probe = io.open(dir .. "/.", "r")
  if probe then
    probe:close()
    io.stderr:write("# note: " .. dir .. " exists; its data files and figures of this scenario are replaced\n")
  end
  return figure.folder(dir, 2)
end

-- Write the gnuplot script `name` into dir (whole or not at all) and run
-- it from dir (demon.figure.gnuplot).  True when the figures were drawn.
M.figure = figure.gnuplot

-- A time-weighted histogram's mode after a 3-point running mean (the
-- lattice of populations is fine enough that single bins are noisy).
function M.mode(weights, first, last)
  local best, at = -1, first
  for i = first, last do
    local w = (weights[i - 1] or weights[i]) + 2 * weights[i] + (weights[i + 1] or weights[i])
    if w > best then best, at = w, i end
  end
  return at
end

return M
