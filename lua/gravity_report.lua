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
-- Command line of every scenario:  demon scenarios/NAME.lua [quick|smoke] [seed=N] [OUTDIR]
-- (OUTDIR defaults to out/NAME), the scenario's own words (`words`) and its
-- own integer settings key=N (`values`, with their defaults).
-- quick: under a minute, the shape of the results; smoke: a few seconds,
-- only that the script runs and writes its files (the tests use it).
-- Data files themselves are written with demon.columns (a `#` header with
-- every parameter, the seed and the version; written whole or not at all).

local M = {}

function M.options(args, name, words, values)
  local opt = { quick = false, seed = 1, outdir = "out/" .. name }
  for k, v in pairs(values or {}) do opt[k] = v end
  for i = 1, #(args or {}) do
    local a = args[i]
    if a == "quick" then opt.quick = true
    elseif a == "smoke" then opt.quick, opt.smoke = true, true
    elseif words and words[a] then opt[a] = true
    elseif a == "full" then opt.quick = false
    elseif a:match("^seed=") then
      opt.seed = math.tointeger(tonumber(a:sub(6)))
      if not opt.seed or opt.seed < 0 then error(name .. ": seed=N needs an integer N >= 0, got '" .. a .. "'", 2) end
    elseif a:match("^outdir=") then opt.outdir = a:sub(8)
    elseif values and a:match("^[%w_]+=") and values[a:match("^([%w_]+)=")] ~= nil then
      local key = a:match("^([%w_]+)=")
      local v = math.tointeger(tonumber(a:sub(#key + 2)))
      if not v or v < 0 then error(name .. ": " .. key .. "=N needs an integer N >= 0, got '" .. a .. "'", 2) end
      opt[key] = v
    elseif a:match("^%-") or a:match("=") then
      error(name .. ": unknown argument '" .. a .. "' (expected quick, smoke, seed=N or an output folder)", 2)
    else opt.outdir = a end
  end
  return opt
end

local function quoted(path) return "'" .. path:gsub("'", "'\\''") .. "'" end

-- Make the folder (and its parents).  Files already there with the names
-- a scenario writes are replaced; say so rather than do it silently.
function M.folder(dir)
  local probe = io.open(dir .. "/.", "r")
  if probe then
    probe:close()
    io.stderr:write("# note: " .. dir .. " exists; its data files and figures of this scenario are replaced\n")
  end
  local ok = os.execute("mkdir -p " .. quoted(dir))
  if not ok then error("cannot make the folder " .. dir, 2) end
  return dir
end

function M.have_gnuplot()
  return os.execute("command -v gnuplot >/dev/null 2>&1") == true
end

-- Write the gnuplot script `name` into dir (whole or not at all) and, when
-- gnuplot is there and DEMON_NO_GNUPLOT is not set, run it from dir (the
-- script reads and writes files by their bare names).
function M.figure(dir, name, script)
  local path = dir .. "/" .. name
  require("demon.output").atomic_write(path, script)
  if os.getenv("DEMON_NO_GNUPLOT") then return false end
  if not M.have_gnuplot() then
    io.stderr:write("# gnuplot not found: " .. path .. " is written but not drawn\n")
    return false
  end
  local ok = os.execute("cd " .. quoted(dir) .. " && gnuplot " .. quoted(name))
  if not ok then io.stderr:write("# gnuplot failed on " .. path .. "\n") end
  return ok == true
end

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
