-- SPDX-License-Identifier: GPL-3.0-or-later
-- sweep.lua — `demon sweep` and `demon merge`: many independent runs of
-- one script over a grid of parameters and seeds, one process per run.
--
--   demon sweep SCRIPT --grid N=200:2000:200 --grid ratio=1,2,3,5 --seeds 8 [--out DIR]
--   demon sweep SCRIPT ... --tasks | parallel -j8        (or parallel --sshlogin ...)
--   demon sweep SCRIPT ... --task $SLURM_ARRAY_TASK_ID   (sbatch --array=1-TOTAL)
--   demon sweep SCRIPT ... --slurm [--partition P] [--time T] [--cpus-per-task C]
--   demon merge DIR [--summary] [-o FILE]
--   demon sweep --status DIR     the tasks not done: missing, failed, running
--
-- A task is one (grid point, seed).  It runs SCRIPT with its values as
-- arguments `KEY=VALUE` (also in the table demon.params), `seed=S` and
-- `out=FILE`; the script writes its result to FILE.  The task then stores
-- it as DIR/KEY=VALUE_..._seed=S.dat, atomically (a file that exists is
-- whole), with a first header line `# sweep = KEY=VALUE ... seed=S`; side
-- files the script wrote as FILE.EXT become DIR/KEY=..._seed=S.EXT.  A
-- task whose file exists is skipped, so a sweep that was killed resumes
-- where it stopped, whichever way it was run.  DIR/sweep.txt records the
-- script and the fixed parameters (--set); a folder holding another sweep
-- is refused rather than mixed.  Logs of each run: DIR/logs/NAME.log.
--
-- The library is also callable from scripts (the figure scripts use it):
--   local sweep = require "demon.sweep"
--   sweep.run{ script =, grid = { { "N", { 200, 400 } }, ... }, seeds = { 1, 2 },
--              set = { cpp = 2000 }, out = DIR, jobs = 2 }   -- runs the missing tasks
--   sweep.results(DIR)  --> list of { values = { N =, ..., seed = }, path = }
--
-- This file is the public face and the two commands; the work is done in
-- four parts: lua/sweep_plan.lua (the command line, the grid, its tasks
-- and their commands), lua/sweep_jobs.lua (the folder, one task, the job
-- manager), lua/sweep_merge.lua (the results and `demon merge`) and
-- lua/sweep_cost.lua (what the tasks will cost, from the script's own
-- estimate).

local plan = require "demon.sweep_plan"
local jobs = require "demon.sweep_jobs"
local merge = require "demon.sweep_merge"
local cost = require "demon.sweep_cost"

local M = {}

M.tasks = plan.tasks
M.task_command = plan.task_command
M.results = merge.results
M.merge = merge.merge
M.summary = merge.summary

-- spec ("a:b:step", "v1,v2,..." or one value) -> list of strings.
function M.parse_values(spec)
  local list, why = plan.values(spec)
  if not list then error("demon.sweep.parse_values: '" .. spec .. "': " .. why, 2) end
  return list
end

-- Run every missing task of the sweep given (script =, grid = { { KEY,
-- { values } }, ... }, seeds =, set =, out =, jobs =, quiet =), cfg.jobs at
-- a time.  Returns the number that failed.
function M.run(given) return jobs.run(plan.normalise(given)) end

-- ** --slurm: the missing tasks as one Slurm job array (lua/slurm.lua) *******

-- Submit the tasks without a result; the job id on standard output.
local function submit_slurm(cfg)
  jobs.prepare(cfg)
  local tasks = plan.tasks(cfg)
  local todo = plan.missing(cfg, tasks)
  if #todo == 0 then
    io.stderr:write(string.format("sweep: %d tasks in %s, all done already: nothing to submit\n", #tasks, cfg.out))
    return 0
  end
  local id, why = require("demon.slurm").submit(cfg, todo, #tasks, plan.task_command)
  if not id then
    io.stderr:write("demon sweep --slurm: ", why, "\n")
    return 1
  end
  print(id)
  if not cfg.quiet then
    io.stderr:write(string.format("sweep: %d tasks in %s, %d done already: %d submitted as Slurm job %s; " ..
                                  "logs %s/logs/slurm-%s_I.log; once it has ended: demon merge %s\n",
                                  #tasks, cfg.out, #tasks - #todo, #todo, id, cfg.out, id, cfg.out))
    for _, line in ipairs(cost.slurm_lines(cfg, todo)) do io.stderr:write(line, "\n") end
  end
  return 0
end

-- ** Entry points (src/main.c: demon sweep, demon merge) *********************

-- Task cfg.task alone, in this process.
local function one_task(cfg)
  local tasks = plan.tasks(cfg)
  if cfg.task < 1 or cfg.task > #tasks then
    io.stderr:write(string.format("demon sweep: --task %d: there are tasks 1 to %d\n", cfg.task, #tasks))
    return 2
  end
  jobs.prepare(cfg)
  return jobs.run_task(cfg, tasks[cfg.task]) and 0 or 1
end

-- ** Before a sweep starts: its script, and the arguments it takes ****************

-- The code `demon -e` runs before the script in the probe: the task's
-- values in demon.params as a task has them, and the run stopped, as a
-- success, where the script makes its first system (its arguments are
-- read by then) or after 10^8 Lua instructions, whichever comes first.
-- A script that declares its command line (demon.args) with an estimate
-- of its cost is stopped where it has read it, and first writes the
-- estimate of every task (the file TASKS, one task's arguments a line)
-- into the file EST: "SECONDS BYTES" a line, "? ?" for a task it would
-- refuse.
local probe_code = [[
demon.params = {}
for _, a in ipairs(arg) do
  local k, v = a:match("^([%%w_]+)=(.*)$")
  if k then demon.params[k] = tonumber(v) or v end
end
local function stop() io.stdout:flush() os.exit(0, true) end
demon.new = stop
debug.sethook(stop, "", 100000000)
local args = require "demon.args"
args.on_parse = function(spec)
  if not spec.estimate then stop() end
  local out = io.open(%q, "w")
  for line in io.lines(%q) do
    local words = { [0] = arg[0] }
    for w in line:gmatch("[^\t]+") do words[#words + 1] = w end
    local o = args.read(words, spec)
    if o then out:write(string.format("%%.17g %%.17g\n", spec.estimate(o))) else out:write("? ?\n") end
  end
  out:close()
  stop()
end
]]

-- The arguments a task gives its script: the --set values, its grid
-- values, seed=S and out=FILE.
local function task_args(cfg, t, out)
  local list = {}
  for _, kv in ipairs(cfg.set) do list[#list + 1] = kv[1] .. "=" .. kv[2] end
  for _, kv in ipairs(t.values) do list[#list + 1] = kv[1] .. "=" .. kv[2] end
  list[#list + 1] = "seed=" .. t.seed
  list[#list + 1] = "out=" .. out
  return list
end

local function read_estimates(path, n)
  local f = io.open(path, "r")
  if not f then return nil end
  local list = {}
  for line in f:lines() do
    local s, b = line:match("^(%S+) (%S+)$")
    list[#list + 1] = { seconds = tonumber(s), bytes = tonumber(b) }
  end
  f:close()
  if #list == n then return list end
end

-- Run task 1's command line up to its first system, in a process of its
-- own: a script that refuses its arguments (a key it does not take, a
-- value it cannot read: exit status 2, as point.lua and demon.args do)
-- says so here, once, before any folder is made.  Returns true and the
-- estimates of every task's cost (nil if the script has none), or false
-- and the script's message.
local function probe(cfg)
  local tasks = plan.tasks(cfg)
  if #tasks == 0 then return true end
  local argv = plan.task_argv(cfg, 1)
  local base = os.tmpname()
  local lines = {}
  for i, t in ipairs(tasks) do lines[i] = table.concat(task_args(cfg, t, base .. ".dat"), "\t") end
  require("demon.atomic").write(base .. ".tasks", table.concat(lines, "\n") .. "\n")
  local code_text = string.format(probe_code, base .. ".est", base .. ".tasks")
  local script_args = { argv[1], "-e", code_text, cfg.script }
  for _, a in ipairs(task_args(cfg, tasks[1], base .. ".dat")) do script_args[#script_args + 1] = a end
  local sys = require "demon.sys"
  local pid, err = sys.spawn(script_args, { log = base })
  local function clean() for _, ext in ipairs { "", ".dat", ".tasks", ".est" } do os.remove(base .. ext) end end
  if not pid then clean() return false, err end
  local ok, _, code = pcall(sys.wait, pid)
  if not ok then sys.kill(pid, "TERM") sys.wait(pid) clean() error(_, 0) end
  local f = io.open(base, "r")
  local said = f and f:read("a") or ""
  if f then f:close() end
  local estimates = read_estimates(base .. ".est", #tasks)
  clean()
  -- exit status 2 is a refused command line; any other failure is the
  -- runs' to report (a script may fail for one value and not another)
  if code ~= 2 then return true, estimates end
  return false, said:match("demon: ([^\n]+)") or said:match("([^\n]+)") or "exit status 2"
end

-- The checks of a sweep before anything is made: the script is there, and
-- takes task 1's arguments.  Returns nil, or the exit status and the
-- message of a refusal.
local function check_script(cfg)
  if not plan.exists(cfg.script) then
    return 2, "demon sweep: " .. cfg.script .. ": no such script (nothing was made)"
  end
  jobs.check_folder(cfg)
  local ok, why = probe(cfg)
  if ok then cfg.estimates = why end
  if not ok then
    local t = plan.tasks(cfg)[1]
    return 2, "demon sweep: " .. cfg.script .. " refuses the arguments of task 1 (" .. t.name .. "): " .. why ..
              "; nothing was made"
  end
end

-- ** demon sweep --status DIR ****************************************************

local function status_main(dir)
  if not dir then io.stderr:write("demon sweep --status: which sweep folder?\n") return 2 end
  local f = io.open(dir .. "/sweep.txt", "r")
  if not f then
    io.stderr:write("demon sweep --status: ", dir, " holds no sweep (no ", dir, "/sweep.txt)\n")
    return 2
  end
  local r = jobs.read_record(f:read("a"))
  f:close()
  local set = {}
  for _, line in ipairs(r.set) do
    local k, v = line:match("^set ([%w_]+) = (.*)$")
    if k then set[#set + 1] = { k, v } end
  end
  local cfg = { script = r.script or "?", grid = r.grid, seeds = #r.seeds > 0 and r.seeds or { 1 }, set = set,
                out = dir, max_tasks = math.huge }
  local count = { done = 0, missing = 0, failed = 0, running = 0 }
  local list = jobs.status(cfg)
  for _, e in ipairs(list) do
    count[e.state] = count[e.state] + 1
    if e.state ~= "done" then
      print(string.format("%-8s %s%s", e.state, e.task.name, e.why and ("  (" .. e.why .. ")") or ""))
    end
  end
  io.stderr:write(string.format("sweep: %d tasks in %s: %d done, %d missing, %d failed, %d running\n",
                                #list, dir, count.done, count.missing, count.failed, count.running))
  return count.done == #list and 0 or 1
end

local function sweep_main(args)
  if args[1] == "--status" then
    if #args > 2 then io.stderr:write("demon sweep --status: unexpected argument '", args[3], "'\n") return 2 end
    return status_main(args[2])
  end
  local ok, cfg = pcall(plan.parse, args)
  if not ok then
    if type(cfg) == "table" and cfg.usage_error then
      io.stderr:write("demon sweep: ", cfg.usage_error, "\n", plan.usage)
      return 2
    end
    error(cfg, 0)
  end
  if cfg.help then io.write(plan.usage) return 0 end
  if not cfg.task then
    local status, why = check_script(cfg)
    if status then io.stderr:write(why, "\n") return status end
  elseif not plan.exists(cfg.script) then
    io.stderr:write("demon sweep: ", cfg.script, ": no such script\n")
    return 2
  end
  if cfg.list then
    for i = 1, #plan.tasks(cfg) do print(plan.task_command(cfg, i)) end
    return 0
  end
  if not cfg.task and not cfg.yes then
    local todo = plan.missing(cfg, plan.tasks(cfg))
    if #todo > plan.ASK_TASKS then
      local c = cost.of(cfg, todo)
      io.stderr:write(string.format("demon sweep: %d tasks to run, more than %d: give --yes to run them " ..
                                    "(--tasks lists them; the grid: %s)%s\n", #todo, plan.ASK_TASKS,
                                    plan.describe_grid(cfg), c and ("; " .. cost.text(cfg, c)) or ""))
      return 2
    end
  end
  if not cfg.task and not cfg.slurm and not cfg.list and not cfg.quiet then
    local line = cost.local_line(cfg, plan.missing(cfg, plan.tasks(cfg)))
    if line then io.stderr:write(line, "\n") end
  end
  if cfg.slurm then return submit_slurm(cfg) end
  if cfg.task then return one_task(cfg) end
  local failed, signalled = jobs.run(cfg)
  if not failed then return signalled end
  return failed == 0 and 0 or 1
end

local function merge_main(args)
  local dir, out, summary
  local i = 1
  while i <= #args do
    if args[i] == "-o" or args[i] == "--out" then i = i + 1; out = args[i]
    elseif args[i] == "--summary" then summary = true
    elseif args[i] == "--help" or args[i] == "-h" then io.write(plan.usage) return 0
    elseif not dir then dir = args[i]
    else io.stderr:write("demon merge: unexpected argument '", args[i], "'\n") return 2 end
    i = i + 1
  end
  if not dir then io.stderr:write("demon merge: no folder given\n", plan.usage) return 2 end
  local files, rows = (summary and merge.summary or merge.merge)(dir, out)
  if out then io.stderr:write(string.format("merge: %d runs, %d rows -> %s\n", files, rows, out)) end
  return 0
end

-- demon COMMAND ARGS...: returns the exit status.
function M.main(command, ...)
  local args = { ... }
  if command == "merge" then return merge_main(args) end
  return sweep_main(args)
end

return M
