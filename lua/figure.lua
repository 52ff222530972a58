-- SPDX-License-Identifier: GPL-3.0-or-later
-- figure.lua — what every figure script shares, the paper's
-- (lua/paper.lua) and the gravity scenarios' (lua/gravity_report.lua):
-- the output folder, and one way to run gnuplot.  (Their command line is
-- demon.args's, as every script's.)
--
--   local figure = require "demon.figure"
--   figure.folder(dir)                  -- made with its parents
--   figure.gnuplot(dir, "fig4.gp", text) --> true when gnuplot drew it

local atomic = require "demon.atomic"
local sys = require "demon.sys"

local M = {}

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
