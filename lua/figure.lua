-- SPDX-License-Identifier: GPL-3.0-or-later
-- figure.lua — what every figure script shares, the paper's
-- (lua/paper.lua) and the gravity scenarios' (lua/gravity_report.lua):
-- one command-line grammar, the output folder, and one way to run gnuplot.
--
--   local figure = require "demon.figure"
--   local cl = figure.command_line(arg, { words = { ring = true }, expected = "quick, smoke or a folder" })
--   --> { mode = "full" | "quick" | "smoke", words = { ring = true }, keys = { { "seed", "3" }, ... },
--         out = FOLDER or nil, script = arg[0], name = "eggers" }
--   figure.folder(dir)                  -- made with its parents
--   figure.gnuplot(dir, "fig4.gp", text) --> true when gnuplot drew it
--
-- The grammar: `demon SCRIPT [quick|smoke|full] [WORD ...] [KEY=VALUE ...] [FOLDER]`, in
-- any order.  A mode word; one of the script's own WORDS; KEY=VALUE (the
-- caller decides which keys it takes); any other word is the output
-- folder.  Refused, in one line with exit status 2 (demon.args), before
-- anything runs: a word that starts with '-', a second folder, and a
-- folder named like a misspelt mode or word ('quik': did you mean
-- 'quick'?) unless it has a '/' (quik/, ./quik) or is a folder already.

local args = require "demon.args"
local atomic = require "demon.atomic"
local sys = require "demon.sys"

local M = {}

local modes = { full = true, quick = true, smoke = true }

local function is_folder(path)
  local f = io.open(path .. "/.", "r")
  if f then f:close() end
  return f ~= nil
end

-- The command line of a figure script (arg: the global `arg`).  opts:
-- words (the script's own words, a set), expected (what the message of a
-- mistake lists), level (of the error, for the caller's line), fn (the
-- function named in the message).
function M.command_line(arg, opts)
  opts = opts or {}
  local script = (arg and arg[0]) or "figure"
  local cl = { mode = "full", words = {}, keys = {}, script = script,
               name = script:match("([^/]+)%.lua$") or "figure" }
  local known = { "full", "quick", "smoke" }
  for w in pairs(opts.words or {}) do known[#known + 1] = w end
  table.sort(known)
  local expected = opts.expected or "quick, smoke, key=value or an output folder"
  for i = 1, (arg and #arg or 0) do
    local a = arg[i]
    local k, v = a:match("^([%w_]+)=(.*)$")
    if k then cl.keys[#cl.keys + 1] = { k, v }
    elseif modes[a] then cl.mode = a
    elseif opts.words and opts.words[a] then cl.words[a] = true
    elseif a:match("^%-") or a:match("=") then
      args.refuse(string.format("unknown argument '%s' (expected %s)", a, expected))
    elseif not a:find("/", 1, true) and args.closest(a, known) and not is_folder(a) then
      args.refuse(string.format("%s; a new output folder of that name is given as %s/",
                                args.unknown("mode", a, known), a))
    elseif cl.out then
      args.refuse(string.format("two output folders, '%s' and '%s' (expected %s)", cl.out, a, expected))
    else cl.out = a end
  end
  return cl
end

-- Make the folder and its parents (as mkdir -p).
function M.folder(dir, level)
  local ok, err = sys.mkdir(dir)
  if not ok then error("demon.figure.folder: " .. err, (level or 1) + 1) end
  return dir
end

local said_missing = false

-- Run gnuplot on dir/name from dir, what it says into the log; true if it ended well.
local function run_gnuplot(dir, name, log)
  local pid, err = sys.spawn({ "gnuplot", name }, { log = dir .. "/" .. log, dir = dir })
  if not pid then
    os.remove(dir .. "/" .. log)                  -- made before gnuplot was looked for
    if not said_missing then io.stderr:write("# gnuplot not drawn (", err, "): the .gp scripts are written\n") end
    said_missing = true
    return false
  end
  local ok, who, code = pcall(sys.wait, pid)
  if not ok then                                  -- Ctrl-C: gnuplot stops too
    sys.kill(pid, "TERM")
    sys.wait(pid)
    error(who, 0)
  end
  if code ~= 0 then io.stderr:write("gnuplot failed on ", dir, "/", name, " (see ", dir, "/", log, ")\n") end
  return code == 0
end

-- Write the gnuplot script NAME into dir (whole or not at all) and, unless
-- DEMON_NO_GNUPLOT is set, run it there when gnuplot is installed: the
-- script names its data files relative to dir and writes its PNG there.
-- What gnuplot says goes to NAME's log (fig8.gp: fig8.log), one per
-- script, so that a folder with two figures keeps both logs.  Returns true
-- if it drew.
function M.gnuplot(dir, name, text)
  local path = dir .. "/" .. name
  local ok, err = atomic.write(path, text)
  if not ok then error("demon.figure.gnuplot: " .. err, 2) end
  if os.getenv("DEMON_NO_GNUPLOT") then return false end
  return run_gnuplot(dir, name, (name:match("^(.*)%.gp$") or name) .. ".log")
end

return M
