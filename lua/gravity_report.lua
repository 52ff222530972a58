-- SPDX-License-Identifier: GPL-3.0-or-later
-- gravity_report.lua — what the gravity scenarios share around the physics:
-- their command line, their output folder and their gnuplot figures.
--
--   local report = require "demon.gravity_report"
--   local opt = report.options(arg, "eggers")   --> { quick =, smoke =, outdir =, seed = }
--   local opt = report.options(arg, "compartments", { ring = true })  -- and opt.ring
--   local opt = report.options(arg, "bidisperse", nil, { large = 33 })  -- large=N, opt.large
--   report.folder(opt.outdir)                    -- made if need be
--   report.figure(opt.outdir, "eggers.gp", script) --> true when the PNGs were drawn
--
-- The command line and the figure runner are lua/figure.lua's, shared
-- with the paper's scripts.
-- Command line of every scenario:  demon scenarios/NAME.lua [quick|smoke] [seed=N] [OUTDIR]
-- (OUTDIR defaults to out/NAME), the scenario's own words (`words`) and its
-- own integer settings key=N (`values`, with their defaults).
-- quick: under a minute, the shape of the results; smoke: a few seconds,
-- only that the script runs and writes its files (the tests use it).
-- Data files themselves are written with demon.columns (a `#` header with
-- every parameter, the seed and the version; written whole or not at all).

local figure = require "demon.figure"

local M = {}

-- An integer >= 0 of key=N, or an error naming the argument.
local function count(key, text)
  local v = math.tointeger(tonumber(text))
  if not v or v < 0 then
    error("demon.gravity_report.options: " .. key .. "=N needs an integer N >= 0, got '" .. key .. "=" .. text .. "'", 3)
  end
  return v
end

-- The command line (demon.figure's grammar) of the scenario `name`:
-- { quick, smoke, seed, outdir }, its words set to true, its values
-- (key -> default) read as integers >= 0.
function M.options(args, name, words, values)
  local expected = "quick, smoke, seed=N or an output folder"
  local cl = figure.command_line(args, { words = words, fn = "demon.gravity_report.options", level = 2,
                                         expected = expected })
  local opt = { quick = cl.mode ~= "full", smoke = cl.mode == "smoke" or nil, seed = 1,
                outdir = cl.out or ("out/" .. name) }
  for k, v in pairs(values or {}) do opt[k] = v end
  for w in pairs(cl.words) do opt[w] = true end
  for _, kv in ipairs(cl.keys) do
    local key, v = kv[1], kv[2]
    if key == "seed" then opt.seed = count(key, v)
    elseif key == "outdir" then opt.outdir = v
    elseif values and values[key] ~= nil then opt[key] = count(key, v)
    else
      error("demon.gravity_report.options: unknown argument '" .. key .. "=" .. v .. "' (expected " .. expected .. ")", 2)
    end
  end
  return opt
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
