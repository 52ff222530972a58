-- SPDX-License-Identifier: GPL-3.0-or-later
-- sweep_jobs.lua — the running half of `demon sweep` (lua/sweep.lua): the
-- sweep's folder and its record, one task in this process, and the job
-- manager that runs the missing tasks K at a time, each its own process.
--
--   local jobs = require "demon.sweep_jobs"
--   jobs.prepare(cfg)             -- DIR and DIR/logs made, DIR/sweep.txt checked and written
--   jobs.run_task(cfg, task)      --> true | false (the reason on standard error)
--   jobs.run(cfg)                 --> the number of tasks that failed
--
-- run_task is the one place that gives a script the globals a task's
-- script reads — `arg` and `demon.params` — and it puts back what was
-- there once the script has run.

local demon = require "demon"
local atomic = require "demon.atomic"
local sys = require "demon.sys"
local plan = require "demon.sweep_plan"

local M = {}

local exists = plan.exists

local function mkdir(path)
  local ok, err = sys.mkdir(path)
  if not ok then error("demon.sweep.run: " .. err, 0) end
end

-- ** The folder and its record (DIR/sweep.txt) *********************************

-- FNV-1a, 64 bits, of a file's bytes, as 16 hex digits (nil if unreadable):
-- what tells one script from another of the same name.
local function file_hash(path)
  local f = io.open(path, "rb")
  if not f then return nil end
  local h = -3750763034362895579              -- 0xcbf29ce484222325
  while true do
    local block = f:read(65536)
    if not block then break end
    for i = 1, #block do h = (h ~ block:byte(i)) * 1099511628211 end
  end
  f:close()
  return string.format("%016x", h)
end
M.file_hash = file_hash

local function describe(cfg)
  local lines = { "script = " .. cfg.script, "script_hash = " .. (file_hash(cfg.script) or "?") }
  for _, kv in ipairs(cfg.set) do lines[#lines + 1] = "set " .. kv[1] .. " = " .. kv[2] end
  return table.concat(lines, "\n")
end

local function record(cfg)
  local text = { describe(cfg), "\n# grid:" }
  for _, g in ipairs(cfg.grid) do text[#text + 1] = " " .. g[1] .. "=" .. table.concat(g[2], ",") end
  text[#text + 1] = " seeds=" .. table.concat(cfg.seeds, ",") .. "\n"
  return table.concat(text)
end

-- A record read back: { script =, hash =, set = "k = v\n...", grid = { {k, {v...}} }, seeds = { ... } }.
function M.read_record(text)
  local r = { set = {} , grid = {}, seeds = {} }
  for line in text:gmatch("[^\n]+") do
    local k, v = line:match("^([%w_]+) = (.*)$")
    if k == "script" then r.script = v
    elseif k == "script_hash" then r.hash = v
    elseif line:match("^set ") then r.set[#r.set + 1] = line
    elseif line:match("^# grid:") then
      for key, list in line:gmatch("([%w_]+)=(%S+)") do
        local values = {}
        for x in list:gmatch("[^,]+") do values[#values + 1] = x end
        if key == "seeds" then
          for i, x in ipairs(values) do r.seeds[i] = math.tointeger(tonumber(x)) or x end
        else r.grid[#r.grid + 1] = { key, values } end
      end
    end
  end
  return r
end

-- Refuse a folder that holds another sweep (another script — by its
-- content, whatever its name —, or other fixed values); returns what its
-- sweep.txt holds (nil: none).  prepare then makes the folder and records
-- this sweep: the script's path and hash, the fixed values, the grid.
function M.check_folder(cfg)
  local path = cfg.out .. "/sweep.txt"
  local want = M.read_record(describe(cfg))
  local f, have = io.open(path, "r"), nil
  if f then
    have = f:read("a")
    f:close()
    local old = M.read_record(have)
    local why
    if old.hash and old.hash ~= want.hash then
      why = string.format("it was swept with %s (hash %s), this script is %s (hash %s): another script, " ..
                          "or this one edited, would mix its results with the other's", old.script, old.hash,
                          want.script, want.hash)
    elseif not old.hash and (old.script or ""):match("[^/]+$") ~= want.script:match("[^/]+$") then
      why = "it was swept with " .. tostring(old.script) .. ", not " .. want.script
    elseif table.concat(old.set, "\n") ~= table.concat(want.set, "\n") then
      why = "its fixed values are\n" .. table.concat(old.set, "\n") .. "\nthis sweep's are\n" .. table.concat(want.set, "\n")
    end
    if why then
      error("demon.sweep.run: " .. cfg.out .. " holds another sweep (see its sweep.txt): " .. why ..
            "\nuse another --out", 0)
    end
  end
  return have
end

function M.prepare(cfg)
  local path, have = cfg.out .. "/sweep.txt", M.check_folder(cfg)
  mkdir(cfg.out .. "/logs")
  local text = record(cfg)
  if text == have then return end     -- nothing to write (the folder may be read-only)
  -- every task of a sweep run by GNU parallel writes it: each through its
  -- own temporary file
  local ok, err = atomic.write(path, text)
  if not ok then error("demon.sweep.run: " .. err, 0) end
end

-- ** One task, in this process ******************************************************

local function token()
  local f = io.open("/proc/self/stat", "r")
  local pid = f and f:read("*n")
  if f then f:close() end
  return tostring(pid or math.random(1, 1e9)) .. "-" .. tostring(os.time())
end

-- The files beside PATH whose names are PATH's name, then `sep`, then
-- more: { path =, rest = } each (rest what follows sep).
local function beside(path, sep)
  local dir, base = path:match("^(.*)/([^/]*)$")
  local prefix, list = base .. sep, {}
  for _, name in ipairs(sys.list(dir) or {}) do
    if #name > #prefix and name:sub(1, #prefix) == prefix then
      list[#list + 1] = { path = dir .. "/" .. name, rest = name:sub(#prefix + 1) }
    end
  end
  return list
end

-- A script may write side files beside its result: out .. "." .. EXT, or
-- out with its .dat replaced by .EXT (EXT letters, digits, underscores),
-- e.g. point.lua's .joint and .series.  They become DIR/NAME.EXT, renamed
-- before the result is stored, so that a result never stands without its
-- side files (a task whose result is missing runs again, and writes them
-- again).  out is NAME.dat in a folder of the run's own (run_folder), so
-- that what the script writes of its name (point.lua's `# main = `) is
-- the final one.
local function side_files(tmp)
  local list = {}
  for _, f in ipairs(beside(tmp:gsub("%.dat$", ""), ".")) do
    local ext = f.rest:gsub("^dat%.", "")
    if ext ~= "dat" and ext:match("^[%w_]+$") then list[#list + 1] = { path = f.path, ext = ext } end
  end
  return list
end

local function move_side_files(cfg, task, tmp)
  for _, f in ipairs(side_files(tmp)) do
    local dest = cfg.out .. "/" .. task.name .. "." .. f.ext
    local ok, err = os.rename(f.path, dest)
    if not ok then return false, "cannot store the side file " .. dest .. ": " .. tostring(err) end
  end
  return true
end

local function remove_side_files(tmp)
  for _, f in ipairs(side_files(tmp)) do os.remove(f.path) end
end

-- A run's own folder and what is left in it (os.remove takes an empty
-- folder); a plain file of that name, from an older demon, goes too.
local function remove_folder(path)
  for _, name in ipairs(sys.list(path) or {}) do os.remove(path .. "/" .. name) end
  os.remove(path)
end

-- The script's arguments KEY=VALUE and the same values in demon.params
-- (numbers where they are numbers): the fixed ones, the task's, seed, out.
local function task_arguments(cfg, task, out)
  local params, args = {}, {}
  local function put(k, v)
    params[k] = tonumber(v) or v
    args[#args + 1] = k .. "=" .. v
  end
  for _, kv in ipairs(cfg.set) do put(kv[1], kv[2]) end
  for _, kv in ipairs(task.values) do put(kv[1], kv[2]) end
  put("seed", tostring(task.seed))
  put("out", out)
  return args, params
end

-- Run the script as `demon SCRIPT ARGS...` would, with demon.params set
-- while it runs.  Returns true, or false and the error.
local function run_script(script, args, params)
  local saved_arg, saved_params = arg, demon.params
  demon.params = params
  arg = { [0] = script }
  for i, a in ipairs(args) do arg[i] = a end
  local chunk, err = loadfile(script)
  local ok = chunk ~= nil
  if ok then ok, err = xpcall(chunk, demon.errorhandler, table.unpack(args)) end
  arg, demon.params = saved_arg, saved_params
  collectgarbage()
  return ok, err
end

-- The result the script wrote to tmp, stored as the task's file with its
-- `# sweep =` line, its side files first.  Returns true, or false and why.
local function store_result(cfg, task, tmp)
  local f = io.open(tmp, "r")
  if not f then return false, "the script wrote no result to out=" .. tmp end
  local body = f:read("a")
  f:close()
  local moved, why = move_side_files(cfg, task, tmp)
  if not moved then
    os.remove(tmp)
    return false, why
  end
  local line = {}
  for _, kv in ipairs(task.values) do line[#line + 1] = kv[1] .. "=" .. kv[2] end
  line[#line + 1] = "seed=" .. task.seed
  local written, err = atomic.write(plan.result_path(cfg, task), "# sweep = " .. table.concat(line, " ") .. "\n" .. body)
  os.remove(tmp)
  return written, err
end

-- A sweep killed while a result was being written leaves that result's
-- temporary file (NAME.dat.tmp.XXXXXX, demon.atomic's) beside the
-- results; the task runs again, and its temporaries go first, so that a
-- resumed sweep leaves only whole results.  (A task runs in one process
-- at a time: no one else is writing them.)
local function remove_stale_temporaries(cfg, task)
  for _, f in ipairs(beside(plan.result_path(cfg, task), ".tmp.")) do os.remove(f.path) end
  for _, f in ipairs(beside(cfg.out .. "/logs/" .. task.name, ".")) do
    if f.rest:match("^[%d-]+%.run$") then remove_folder(f.path) end
  end
end

-- Run one task here, unless its result exists.  What went wrong goes to
-- standard error as `sweep: NAME: why` (the job manager reads it back).
function M.run_task(cfg, task)
  if exists(plan.result_path(cfg, task)) then
    if not cfg.quiet then io.stderr:write("sweep: ", task.name, ": done already\n") end
    return true
  end
  remove_stale_temporaries(cfg, task)
  local folder = cfg.out .. "/logs/" .. task.name .. "." .. token() .. ".run"
  mkdir(folder)
  local tmp = folder .. "/" .. task.name .. ".dat"
  local ok, err = run_script(cfg.script, task_arguments(cfg, task, tmp))
  if ok then
    ok, err = store_result(cfg, task, tmp)
  else
    os.remove(tmp)
  end
  remove_side_files(tmp)
  remove_folder(folder)
  if not ok then io.stderr:write("sweep: ", task.name, ": ", tostring(err), "\n") end
  return ok
end

-- ** The job manager ************************************************************

-- Start task t, its output into its log; it leads a process group of
-- its own (demon.sys), so that stopping it stops whatever it started.
local function launch(cfg, t)
  local log = cfg.out .. "/logs/" .. t.name .. ".log"
  local pid, err = sys.spawn(plan.task_argv(cfg, t.index), { log = log })
  if not pid then error("demon.sweep.run: " .. t.name .. ": " .. err, 0) end
  return { task = t, pid = pid, log = log }
end

-- Why a run failed, from its log: the first line of the error it reported.
local function reason(log, name)
  local f = io.open(log, "r")
  if not f then return nil end
  local why
  for line in f:lines() do
    why = line:match("^sweep: " .. name:gsub("%p", "%%%0") .. ": (.+)$") or line:match("^demon: (.+)$")
    if why then break end
  end
  f:close()
  return why
end

local function duration(s)
  if s ~= s or s == math.huge then return "?" end
  if s < 90 then return string.format("%.0f s", s) end
  if s < 5400 then return string.format("%.0f min", s / 60) end
  return string.format("%.1f h", s / 3600)
end

-- What the job manager says on standard error: on a terminal one line
-- redrawn in place, in a log one line per run done.
local Report = {}
Report.__index = Report

local function report(cfg, total, skipped, todo)
  return setmetatable({ quiet = cfg.quiet, tty = sys.isatty(io.stderr), total = total, skipped = skipped,
                        todo = todo, done = 0, failed = 0, start = os.time(), shown = -1 }, Report)
end

function Report:say(s, always)
  if self.quiet and not always then return end
  if self.tty then io.stderr:write("\r\27[K", s) else io.stderr:write(s, "\n") end
  io.stderr:flush()
end

function Report:progress(running)
  if not self.tty and self.shown == self.done then return end
  self.shown = self.done
  local rate = self.done > 0 and self.done / math.max(os.time() - self.start, 1) or 0
  local left = rate > 0 and (self.todo - self.done) / rate or math.huge
  self:say(string.format("sweep: %d/%d done (%d skipped, %d failed), %d running, %.1f runs/min, %s left",
                         self.skipped + self.done, self.total, self.skipped, self.failed, running, rate * 60,
                         self.done == self.todo and "0 s" or duration(left)))
end

-- Run r ended with code (128 + the signal if a signal killed it).
function Report:ended(cfg, r, code, signal)
  self.done = self.done + 1
  if code == 0 and exists(plan.result_path(cfg, r.task)) then return end
  self.failed = self.failed + 1
  local why = reason(r.log, r.task.name)
  self:say(string.format("sweep: %s failed (%s)%s; see %s\n", r.task.name,
                         signal and ("killed by " .. signal) or ("exit " .. code), why and (": " .. why) or "",
                         r.log), true)
end

-- Keep `jobs` tasks of todo running until all have ended.
local function manage(cfg, todo, jobs, rep, running)
  local next_task = 1
  while next_task <= #todo or #running > 0 do
    while #running < jobs and next_task <= #todo do
      running[#running + 1] = launch(cfg, todo[next_task])
      next_task = next_task + 1
    end
    rep:progress(#running)
    local pids = {}
    for k, r in ipairs(running) do pids[k] = r.pid end
    -- asleep until a run ends (on a terminal at most a second, for the
    -- progress line's clock); Ctrl-C and SIGTERM raise "interrupted"
    local pid, code, signal = sys.wait(pids, rep.tty and 1 or nil)
    if pid then
      for k, r in ipairs(running) do
        if r.pid == pid then rep:ended(cfg, table.remove(running, k), code, signal) break end
      end
    elseif code then
      error("demon.sweep.run: " .. code, 0)
    end
  end
end

-- Run every missing task, cfg.jobs at a time.  Returns the number that
-- failed.  An error stops the runs under way; a signal (Ctrl-C) too, and
-- returns nil and the exit status of the signal (128 + its number).
function M.run(cfg)
  M.prepare(cfg)
  local tasks = plan.tasks(cfg)
  local todo = plan.missing(cfg, tasks)
  local jobs = cfg.jobs or sys.cores()
  local rep = report(cfg, #tasks, #tasks - #todo, #todo)
  if not cfg.quiet then
    io.stderr:write(string.format("sweep: %d tasks in %s, %d done already, %d to run, %d at a time\n",
                                  #tasks, cfg.out, #tasks - #todo, #todo, jobs))
  end
  local running = {}
  local ok, err = pcall(manage, cfg, todo, jobs, rep, running)
  if not ok then
    for _, r in ipairs(running) do sys.kill(r.pid, "TERM") end
    if rep.tty then io.stderr:write("\n") end
    local by = type(err) == "string" and err:match("interrupted by (SIG%u+)$")
    if type(err) == "string" and (by or err:match("interrupted$")) then
      -- a signal (Ctrl-C, SIGTERM, SIGHUP): one line, no traceback; the
      -- exit status that of the signal, as when it stops a script
      for _, r in ipairs(running) do sys.wait(r.pid) end
      local done = #plan.tasks(cfg) - #plan.missing(cfg, tasks)
      io.stderr:write(string.format("sweep: interrupted%s: %d of %d done; run the same command to resume\n",
                                    by and (" by " .. by) or "", done, #tasks))
      return nil, 128 + (({ SIGHUP = 1, SIGTERM = 15 })[by] or 2)
    end
    error(err, 0)
  end
  rep:progress(0)
  if rep.tty and not cfg.quiet then io.stderr:write("\n") end
  return rep.failed
end

-- ** What a sweep folder holds: demon sweep --status ******************************

-- Whether a run's folder (logs/NAME.PID-TIME.run) belongs to a live process.
local function alive(rest)
  local pid = rest:match("^(%d+)%-")
  if not pid then return false end
  local f = io.open("/proc/" .. pid .. "/stat", "r")
  if f then f:close() end
  return f ~= nil
end

-- Each task's state: "done", "running" (a process of this machine has its
-- run folder), "failed" (its log says why, and no result) or "missing"
-- (never run, or cut short by a signal: its log says so).
-- Returns { { task =, state =, why = } ... } in task order.
function M.status(cfg)
  local list = {}
  for _, t in ipairs(plan.tasks(cfg)) do
    local e = { task = t, state = "missing" }
    if exists(plan.result_path(cfg, t)) then e.state = "done"
    else
      for _, f in ipairs(beside(cfg.out .. "/logs/" .. t.name, ".")) do
        if f.rest:match("^[%d-]+%.run$") and alive(f.rest) then e.state = "running" end
      end
      if e.state == "missing" and exists(cfg.out .. "/logs/" .. t.name .. ".log") then
        e.why = reason(cfg.out .. "/logs/" .. t.name .. ".log", t.name)
        -- a run a signal stopped (Ctrl-C on the sweep, scancel) was cut
        -- short, not refused: it is missing, and runs again
        if e.why and e.why:match("^interrupted") then e.why = "cut short: " .. e.why
        elseif e.why then e.state = "failed" end
      end
    end
    list[#list + 1] = e
  end
  return list
end

return M
