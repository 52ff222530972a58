-- SPDX-License-Identifier: GPL-3.0-or-later
-- sweep_plan.lua — the planning half of `demon sweep` (lua/sweep.lua): the
-- command line, the grid and its tasks, and the command that runs a task.
-- Nothing here runs or writes anything.
--
--   local plan = require "demon.sweep_plan"
--   plan.values("200:2000:200" [, limit]) --> { "200", "400", ... } | nil, why
--   plan.MAX_TASKS                   the tasks a sweep may have unless --max-tasks says more
--   local cfg = plan.parse(args)     -- raises { usage_error = message }
--   local cfg = plan.normalise{ script =, grid =, seeds =, set =, out = }
--   plan.tasks(cfg)                  --> { { index, values, seed, name }, ... }
--   plan.missing(cfg, tasks)         --> the tasks whose result is not there
--   plan.task_argv(cfg, i), plan.task_command(cfg, i)

local demon = require "demon"

local M = {}

local function quote(s) return "'" .. tostring(s):gsub("'", "'\\''") .. "'" end

-- Whether the file (or, as DIR/., the folder) can be opened.
function M.exists(path)
  local f = io.open(path, "r")
  if f then f:close() return true end
  return false
end

-- ** Grids and tasks *********************************************************

-- A number as the text of a file name: whole numbers without a point.
function M.number_text(v)
  if math.type(v) == "integer" then return string.format("%d", v) end
  if v == math.floor(v) and math.abs(v) < 2 ^ 53 then return string.format("%d", math.floor(v)) end
  return (string.format("%.10g", v))
end

-- The tasks a sweep may have (grid points times seeds) unless --max-tasks
-- allows more: a plan beyond it is a mistake, refused before it is built.
M.MAX_TASKS = 100000

-- More tasks to run than this is asked about: --yes runs them (a range
-- with a step too fine, 200:2000:1, is 1801 of them).
M.ASK_TASKS = 1000

-- The grid in a few words: "N: 1801 values x ratio: 3 values x 8 seeds".
function M.describe_grid(cfg)
  local parts = {}
  for _, g in ipairs(cfg.grid) do parts[#parts + 1] = g[1] .. ": " .. #g[2] .. " values" end
  parts[#parts + 1] = #cfg.seeds .. (#cfg.seeds == 1 and " seed" or " seeds")
  return table.concat(parts, " x ")
end

local function too_many(count, limit, what)
  return string.format("%.4g %s, more than the %d tasks a sweep may have (--max-tasks N allows more)",
                       count, what or "tasks", limit)
end

-- "a:b:step" (inclusive) -> list of strings, or nil and what is wrong;
-- at most `limit` values.  The count and the values are computed without
-- overflow: (TO - FROM) / STEP as TO / STEP - FROM / STEP when the
-- difference is past the largest double.
local function range(a, b, step, limit)
  local x, y, s = tonumber(a), tonumber(b), tonumber(step)
  if not x then return nil, "FROM '" .. a .. "' is not a number (expected FROM:TO:STEP)" end
  if not y then return nil, "TO '" .. b .. "' is not a number (expected FROM:TO:STEP)" end
  if not s then return nil, "STEP '" .. step .. "' is not a number (expected FROM:TO:STEP)" end
  if not (x > -math.huge and x < math.huge and y > -math.huge and y < math.huge) then
    return nil, "FROM and TO must be finite"
  end
  if not (s > 0 and s < math.huge) then return nil, "STEP must be > 0 and finite" end
  if x > y then return nil, "FROM is above TO, so the range holds no values" end
  local span = (y - x) / s
  if span == math.huge then span = y / s - x / s end
  if not (span + 1 <= limit) then return nil, "the range holds " .. too_many(math.floor(span + 1), limit, "values") end
  local list = {}
  for i = 0, math.floor(span + 1e-9) do
    local v = x + i * s
    if v == math.huge or v == -math.huge or v ~= v then v = 2 * (x / 2 + i * (s / 2)) end
    list[#list + 1] = M.number_text(v)
  end
  return list
end

-- "a:b:step" (inclusive), "v1,v2,...", or one value -> list of strings;
-- or nil and what is wrong with spec.  At most limit values (default
-- M.MAX_TASKS).  A range names its step: "200:2000" (1801 values, step 1
-- unsaid) and "20:40:10:5" are refused, not read as a guess.
function M.values(spec, limit)
  limit = limit or M.MAX_TASKS
  local a, b, step = spec:match("^([^:]*):([^:]*):([^:]*)$")
  if a then return range(a, b, step, limit) end
  if spec:find(":", 1, true) then
    local parts = select(2, spec:gsub(":", "")) + 1
    if parts == 2 then
      local x, y = spec:match("^([^:]*):([^:]*)$")
      return nil, string.format("a range needs its step: FROM:TO:STEP (e.g. %s:%s:STEP)", x, y)
    end
    return nil, string.format("%d parts between colons: expected FROM:TO:STEP, or values V1,V2,...", parts)
  end
  local list = {}
  for v in spec:gmatch("[^,]+") do list[#list + 1] = v end
  if #list == 0 then return nil, "no values" end
  return list
end

-- The task of one grid point (point: { {key, text} ... }) and one seed.
local function task(point, seed, index)
  local values, parts = {}, {}
  for i, kv in ipairs(point) do
    values[i] = kv
    parts[i] = kv[1] .. "=" .. kv[2]
  end
  parts[#parts + 1] = "seed=" .. seed
  return { index = index, values = values, seed = seed, name = table.concat(parts, "_") }
end

-- The tasks of a sweep, in order: every grid point (the last axis varying
-- fastest), then every seed.  Each is { index, values = { {key, text} ... },
-- seed, name }.
function M.tasks(cfg)
  local count, limit = M.count(cfg), cfg.max_tasks or M.MAX_TASKS
  if count > limit then error("demon.sweep: " .. too_many(count, limit), 2) end
  local tasks, point = {}, {}
  local function rec(axis)
    if axis > #cfg.grid then
      for _, seed in ipairs(cfg.seeds) do tasks[#tasks + 1] = task(point, seed, #tasks + 1) end
      return
    end
    local key, list = cfg.grid[axis][1], cfg.grid[axis][2]
    for _, v in ipairs(list) do
      point[axis] = { key, tostring(v) }
      rec(axis + 1)
    end
    point[axis] = nil
  end
  rec(1)
  return tasks
end

-- How many tasks cfg has: its grid points times its seeds (a float: no
-- overflow).
function M.count(cfg)
  local n = #cfg.seeds + 0.0
  for _, g in ipairs(cfg.grid) do n = n * #g[2] end
  return n
end

function M.result_path(cfg, t) return cfg.out .. "/" .. t.name .. ".dat" end

-- The tasks of the list whose result is not there yet.
function M.missing(cfg, tasks)
  local todo = {}
  for _, t in ipairs(tasks) do if not M.exists(M.result_path(cfg, t)) then todo[#todo + 1] = t end end
  return todo
end

-- A sweep given from a script, as the command line gives it: values as
-- text, the fixed values as a list sorted by key.
function M.normalise(given)
  local cfg = {}
  for k, v in pairs(given) do cfg[k] = v end
  cfg.grid, cfg.seeds, cfg.set = {}, {}, {}
  for _, g in ipairs(given.grid or {}) do
    local list = {}
    for i, v in ipairs(g[2]) do list[i] = type(v) == "number" and M.number_text(v) or tostring(v) end
    cfg.grid[#cfg.grid + 1] = { g[1], list }
  end
  for i, s in ipairs(given.seeds or { 1 }) do cfg.seeds[i] = math.tointeger(s) or s end
  local set = given.set or {}
  if set[1] == nil and next(set) then                   -- a plain table of fixed values
    for k, v in pairs(set) do cfg.set[#cfg.set + 1] = { k, tostring(v) } end
    table.sort(cfg.set, function(a, b) return a[1] < b[1] end)
  else
    for i, kv in ipairs(set) do cfg.set[i] = { kv[1], tostring(kv[2]) } end
  end
  return cfg
end

-- ** The command line ***********************************************************

M.usage = [=[
usage: demon sweep SCRIPT [--grid KEY=SPEC]... [--seeds SPEC] [--set KEY=VALUE]...
                          [--out DIR] [--jobs K] [--tasks | --task I] [--demon PATH] [--quiet]
                          [--max-tasks N] [--yes]
                          [--slurm [--partition P] [--time T] [--cpus-per-task C]
                                   [--account A] [--qos Q] [--mem M] [--constraint F]
                                   [--sbatch-arg ARG]...]
       demon sweep --status DIR
       demon merge DIR [--summary] [-o FILE]

Runs SCRIPT once per grid point and seed, each in its own process, K at a
time (default: every core), and keeps each result in DIR (default
out/sweep-SCRIPTNAME).  SPEC is FROM:TO:STEP (inclusive), a list V1,V2,...
or one value (a range names its step; a key goes on one --grid or --set);
--seeds S means seeds 1..S.  The script gets KEY=VALUE,
seed=S and out=FILE as arguments (and as demon.params) and must write its
result to FILE.  Runs whose result exists are skipped: a killed sweep
resumes.  Before anything is made, the script must exist and take task 1's
arguments (run up to its first demon.new).  --tasks prints one command per
task (for GNU parallel or a batch system); --task I runs task I alone
(1-based, e.g. $SLURM_ARRAY_TASK_ID).
--slurm submits the missing tasks to Slurm as one job array (array task I
is task I; sbatch's --partition, --time, --cpus-per-task, --account, --qos,
--mem and --constraint passed through, and any other option of sbatch as
--sbatch-arg ARG, ARG the option and its value in one word),
prints the job id and returns; logs in DIR/logs/slurm-JOB_I.log.
A sweep (and a submission) first says what it will cost: the tasks,
core-hours, the longest task and the most memory, from the script's own
estimate (demon.args), and for --slurm the --time and --mem that would do.
A sweep of more than 100000 tasks is refused unless --max-tasks N allows it;
one with more than 1000 tasks to run asks for --yes (not --tasks, --task).
Ctrl-C stops the runs under way (a resumed sweep runs them again).
`demon sweep --status DIR` lists the tasks not done (missing, failed with
the reason, running), exit status 0 when every task is done.
`demon merge DIR` gathers the results into one table on standard output,
one block per run, two blank lines apart (gnuplot: `index K` is run K);
--summary writes one row per run instead: its values and every number of
its header (the run's parameters and summary, e.g. mean_abs_eps).
]=]

-- A mistake on the command line: the caller prints it with the usage.
local function die(msg) error({ usage_error = msg }, 0) end

local function whole(text, least)
  local n = math.tointeger(tonumber(text))
  if n and n >= least then return n end
end

-- A key takes one place: on one --grid or one --set (given twice, the
-- last would win and the result's name would carry both).
local function given_once(cfg, k, option)
  for _, g in ipairs(cfg.grid) do
    if g[1] == k then die(option .. ": " .. k .. " is on the grid already (--grid " .. k .. "=" ..
                          table.concat(g[2], ",") .. "): give its values once, as a list or a range") end
  end
  for _, kv in ipairs(cfg.set) do
    if kv[1] == k then die(option .. ": " .. k .. " is set already (--set " .. k .. "=" .. kv[2] .. ")") end
  end
end

local function grid_option(cfg, v)
  local k, spec = v:match("^([%w_]+)=(.+)$")
  if not k then die("--grid expects KEY=SPEC, got '" .. v .. "'") end
  if k == "seed" or k == "out" then die("--grid: '" .. k .. "' is set by the sweep (use --seeds)") end
  given_once(cfg, k, "--grid " .. v)
  local list, why = M.values(spec, cfg.max_tasks)
  if not list then die("--grid " .. k .. "=" .. spec .. ": " .. why) end
  cfg.grid[#cfg.grid + 1] = { k, list }
end

local function seeds_option(cfg, s)
  cfg.seeds = {}
  if s:match("^%d+$") then
    if tonumber(s) > cfg.max_tasks then die("--seeds " .. s .. ": " .. too_many(tonumber(s), cfg.max_tasks, "seeds")) end
    for k = 1, tonumber(s) do cfg.seeds[k] = k end
    if #cfg.seeds == 0 then die("--seeds 0: a sweep needs at least one seed") end
    return
  end
  local list, why = M.values(s, cfg.max_tasks)
  if not list then die("--seeds " .. s .. ": " .. why) end
  for _, v in ipairs(list) do
    local seed = whole(v, 0)
    if not seed then die("--seeds " .. s .. ": '" .. v .. "' is not a seed (a whole number >= 0)") end
    cfg.seeds[#cfg.seeds + 1] = seed
  end
end

local function slurm_time(cfg, v)
  if not require("demon.slurm").valid_time(v) then
    die("--time expects a Slurm time limit (MINUTES, HH:MM:SS, DAYS-HH:MM or UNLIMITED), got '" .. v .. "'")
  end
  cfg.time = v
end

-- The options that take a value: option -> function(cfg, value).
local with_value = {
  ["--grid"] = grid_option,
  ["--seeds"] = seeds_option,
  ["--set"] = function(cfg, v)
    local k, x = v:match("^([%w_]+)=(.*)$")
    if not k then die("--set expects KEY=VALUE, got '" .. v .. "'") end
    if k == "seed" or k == "out" then die("--set: '" .. k .. "' is set by the sweep (use --seeds)") end
    given_once(cfg, k, "--set " .. v)
    cfg.set[#cfg.set + 1] = { k, x }
  end,
  ["--out"] = function(cfg, v) cfg.out = v end,
  ["--max-tasks"] = function() end,          -- read before the others (M.parse)
  ["--jobs"] = function(cfg, v) cfg.jobs = whole(v, 1) or die("--jobs expects a whole number >= 1") end,
  ["--task"] = function(cfg, v) cfg.task = math.tointeger(tonumber(v)) or die("--task expects a task number") end,
  ["--demon"] = function(cfg, v) cfg.demon = v end,
  ["--partition"] = function(cfg, v)
    if not v:match("^[%w_.-]+$") then die("--partition expects a partition name, got '" .. v .. "'") end
    cfg.partition = v
  end,
  ["--time"] = slurm_time,
  ["--cpus-per-task"] = function(cfg, v)
    cfg.cpus_per_task = whole(v, 1) or die("--cpus-per-task expects a whole number >= 1, got '" .. v .. "'")
  end,
  ["--sbatch-arg"] = function(cfg, v)
    if not v:match("^%-%-?[%w]") then
      die("--sbatch-arg expects one of sbatch's options as one word, --OPTION=VALUE (e.g. --sbatch-arg --mail-type=END), got '" .. v .. "'")
    end
    cfg.sbatch_args = cfg.sbatch_args or {}
    cfg.sbatch_args[#cfg.sbatch_args + 1] = v
  end,
}
-- sbatch's --account, --qos, --mem, --constraint: a word each (sbatch
-- judges the value; a space or a quote in it is a mistake here).
for _, k in ipairs(require("demon.slurm").named) do
  with_value["--" .. k] = function(cfg, v)
    if v == "" or v:match("[%s'\"]") then die("--" .. k .. " expects one word (sbatch's --" .. k .. "), got '" .. v .. "'") end
    cfg[k] = v
  end
end
local flags = { ["--tasks"] = "list", ["--slurm"] = "slurm", ["--quiet"] = "quiet", ["--help"] = "help",
                ["--yes"] = "yes" }
local short = { ["-g"] = "--grid", ["-o"] = "--out", ["-j"] = "--jobs", ["-q"] = "--quiet", ["-h"] = "--help" }

-- Options that go only with others.
local function check_combinations(cfg)
  local passed = cfg.partition and "--partition" or cfg.time and "--time" or cfg.cpus_per_task and "--cpus-per-task"
                 or cfg.sbatch_args and "--sbatch-arg"
  for _, k in ipairs(require("demon.slurm").named) do passed = passed or (cfg[k] and "--" .. k) end
  if passed and not cfg.slurm then die(passed .. " is an option of --slurm") end
  if cfg.slurm and (cfg.list or cfg.task) then die("--slurm submits the tasks: it does not go with --tasks or --task") end
end

-- The command line of `demon sweep` -> cfg; a mistake raises
-- { usage_error = message }.
function M.parse(args)
  local cfg = { grid = {}, set = {}, quiet = false, max_tasks = M.MAX_TASKS }
  -- --max-tasks bounds what --grid and --seeds may expand to: read first
  for k = 1, #args - 1 do
    if args[k] == "--max-tasks" then
      cfg.max_tasks = whole(args[k + 1], 1) or die("--max-tasks expects a whole number >= 1, got '" .. args[k + 1] .. "'")
    end
  end
  local i = 1
  while i <= #args do
    local a = short[args[i]] or args[i]
    if with_value[a] then
      i = i + 1
      if args[i] == nil then die("'" .. args[i - 1] .. "' needs a value") end
      with_value[a](cfg, args[i])
    elseif flags[a] then cfg[flags[a]] = true
    elseif a:sub(1, 1) == "-" then die("unknown option '" .. a .. "'")
    elseif not cfg.script then cfg.script = a
    else die("unexpected argument '" .. a .. "'") end
    i = i + 1
  end
  if cfg.help then return cfg end
  if not cfg.script then die("no script given") end
  check_combinations(cfg)
  cfg.seeds = cfg.seeds or { 1 }
  if M.count(cfg) > cfg.max_tasks then die("the grid and seeds make " .. too_many(M.count(cfg), cfg.max_tasks)) end
  cfg.out = cfg.out or ("out/sweep-" .. (cfg.script:match("([^/]+)%.lua$") or "runs"))
  return cfg
end

-- ** The command of a task ******************************************************

-- The words of task i's command, each { text, plain }: a plain word goes
-- into a shell command as it is (options, numbers, and i itself, which
-- may be a shell expression such as "$SLURM_ARRAY_TASK_ID"), any other
-- quoted.
local function task_words(cfg, i)
  local words = { { cfg.demon or demon.executable or "demon" }, { "sweep", true }, { cfg.script } }
  local function add(option, value, plain)
    words[#words + 1] = { option, true }
    words[#words + 1] = { value, plain }
  end
  for _, g in ipairs(cfg.grid) do add("--grid", g[1] .. "=" .. table.concat(g[2], ",")) end
  add("--seeds", table.concat(cfg.seeds, ","), true)
  for _, kv in ipairs(cfg.set) do add("--set", kv[1] .. "=" .. kv[2]) end
  add("--out", cfg.out)
  if cfg.max_tasks and cfg.max_tasks ~= M.MAX_TASKS then add("--max-tasks", tostring(cfg.max_tasks), true) end
  add("--task", tostring(i), true)
  return words
end

-- The program and arguments of task i, for the job manager.
function M.task_argv(cfg, i)
  local argv = {}
  for k, w in ipairs(task_words(cfg, i)) do argv[k] = w[1] end
  return argv
end

-- The same as one shell command (for --tasks and the Slurm script).
function M.task_command(cfg, i)
  local parts = {}
  for k, w in ipairs(task_words(cfg, i)) do parts[k] = w[2] and w[1] or quote(w[1]) end
  return table.concat(parts, " ")
end

return M
