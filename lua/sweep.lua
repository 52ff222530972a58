-- sweep.lua — `demon sweep` and `demon merge`: many independent runs of
-- one script over a grid of parameters and seeds, one process per run.
--
--   demon sweep SCRIPT --grid N=200:2000:200 --grid ratio=1,2,3,5 --seeds 8 [--out DIR]
--   demon sweep SCRIPT ... --tasks | parallel -j8        (or parallel --sshlogin ...)
--   demon sweep SCRIPT ... --task $SLURM_ARRAY_TASK_ID   (sbatch --array=1-TOTAL)
--   demon sweep SCRIPT ... --slurm [--partition P] [--time T] [--cpus-per-task C]
--   demon merge DIR [-o FILE]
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

local atomic = require "demon.atomic"
local columns = require "demon.columns"
local sys = require "demon.sys"

local M = {}

local function quote(s) return "'" .. tostring(s):gsub("'", "'\\''") .. "'" end

local function exists(path)
  local f = io.open(path, "r")
  if f then f:close() return true end
  return false
end

local function mkdir(path)
  local ok, err = sys.mkdir(path)
  if not ok then error("sweep: " .. err, 0) end
end

-- ** Grids and tasks *********************************************************

local function number_text(v)
  if math.type(v) == "integer" then return string.format("%d", v) end
  if v == math.floor(v) and math.abs(v) < 2 ^ 53 then return string.format("%d", math.floor(v)) end
  return (string.format("%.10g", v))
end

-- "a:b:step" (inclusive), "v1,v2,...", or one value -> list of strings;
-- or nil and what is wrong with spec.
local function values(spec)
  local a, b, step = spec:match("^([^:]*):([^:]*):([^:]*)$")
  if not a then a, b = spec:match("^([^:]*):([^:]*)$"); step = a and "1" end
  if a then
    local x, y, s = tonumber(a), tonumber(b), tonumber(step)
    if not x then return nil, "FROM '" .. a .. "' is not a number (expected FROM:TO:STEP)" end
    if not y then return nil, "TO '" .. b .. "' is not a number (expected FROM:TO:STEP)" end
    if not s then return nil, "STEP '" .. step .. "' is not a number (expected FROM:TO:STEP)" end
    if not (s > 0 and s < math.huge) then return nil, "STEP must be > 0 and finite" end
    if x > y then return nil, "FROM is above TO, so the range holds no values" end
    local list = {}
    local n = math.floor((y - x) / s + 1e-9)
    for i = 0, n do list[#list + 1] = number_text(x + i * s) end
    return list
  end
  local list = {}
  for v in spec:gmatch("[^,]+") do list[#list + 1] = v end
  if #list == 0 then return nil, "no values" end
  return list
end

function M.parse_values(spec)
  local list, why = values(spec)
  if not list then error("sweep: '" .. spec .. "': " .. why, 2) end
  return list
end

-- The tasks of a sweep, in order: every grid point (the last axis varying
-- fastest), then every seed.  Each is { index, values = { {key, text} ... },
-- seed, name }.
function M.tasks(cfg)
  local tasks = {}
  local point = {}
  local function rec(axis)
    if axis > #cfg.grid then
      for _, seed in ipairs(cfg.seeds) do
        local values, parts = {}, {}
        for i, kv in ipairs(point) do
          values[i] = kv
          parts[i] = kv[1] .. "=" .. kv[2]
        end
        parts[#parts + 1] = "seed=" .. seed
        tasks[#tasks + 1] = { index = #tasks + 1, values = values, seed = seed,
                              name = table.concat(parts, "_") }
      end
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

local function result_path(cfg, task) return cfg.out .. "/" .. task.name .. ".dat" end

-- ** The command line ***********************************************************

local usage = [=[
usage: demon sweep SCRIPT [--grid KEY=SPEC]... [--seeds SPEC] [--set KEY=VALUE]...
                          [--out DIR] [--jobs K] [--tasks | --task I] [--demon PATH] [--quiet]
                          [--slurm [--partition P] [--time T] [--cpus-per-task C]]
       demon merge DIR [-o FILE]

Runs SCRIPT once per grid point and seed, each in its own process, K at a
time (default: every core), and keeps each result in DIR (default
out/sweep-SCRIPTNAME).  SPEC is FROM:TO:STEP (inclusive), a list V1,V2,...
or one value; --seeds S means seeds 1..S.  The script gets KEY=VALUE,
seed=S and out=FILE as arguments (and as demon.params) and must write its
result to FILE.  Runs whose result exists are skipped: a killed sweep
resumes.  --tasks prints one command per task (for GNU parallel or a batch
system); --task I runs task I alone (1-based, e.g. $SLURM_ARRAY_TASK_ID).
--slurm submits the missing tasks to Slurm as one job array (array task I
is task I; sbatch's --partition, --time and --cpus-per-task passed through),
prints the job id and returns; logs in DIR/logs/slurm-JOB_I.log.
`demon merge DIR` gathers the results into one table on standard output,
one block per run, two blank lines apart (gnuplot: `index K` is run K).
]=]

local function die(msg) error({ usage_error = msg }, 0) end

function M.parse(args)
  local cfg = { grid = {}, seeds = nil, set = {}, quiet = false }
  local i = 1
  local function value(opt)
    i = i + 1
    if args[i] == nil then die("'" .. opt .. "' needs a value") end
    return args[i]
  end
  while i <= #args do
    local a = args[i]
    if a == "--grid" or a == "-g" then
      local k, spec = value(a):match("^([%w_]+)=(.+)$")
      if not k then die("--grid expects KEY=SPEC, got '" .. args[i] .. "'") end
      if k == "seed" or k == "out" then die("--grid: '" .. k .. "' is set by the sweep (use --seeds)") end
      local list, why = values(spec)
      if not list then die("--grid " .. k .. "=" .. spec .. ": " .. why) end
      cfg.grid[#cfg.grid + 1] = { k, list }
    elseif a == "--seeds" then
      local s = value(a)
      cfg.seeds = {}
      if s:match("^%d+$") then
        for k = 1, tonumber(s) do cfg.seeds[k] = k end
        if #cfg.seeds == 0 then die("--seeds 0: a sweep needs at least one seed") end
      else
        local list, why = values(s)
        if not list then die("--seeds " .. s .. ": " .. why) end
        for _, v in ipairs(list) do
          local seed = math.tointeger(tonumber(v))
          if not seed or seed < 0 then die("--seeds " .. s .. ": '" .. v .. "' is not a seed (a whole number >= 0)") end
          cfg.seeds[#cfg.seeds + 1] = seed
        end
      end
    elseif a == "--set" then
      local k, v = value(a):match("^([%w_]+)=(.*)$")
      if not k then die("--set expects KEY=VALUE") end
      cfg.set[#cfg.set + 1] = { k, v }
    elseif a == "--out" or a == "-o" then cfg.out = value(a)
    elseif a == "--jobs" or a == "-j" then
      cfg.jobs = math.tointeger(tonumber(value(a)))
      if not cfg.jobs or cfg.jobs < 1 then die("--jobs expects a whole number >= 1") end
    elseif a == "--tasks" then cfg.list = true
    elseif a == "--task" then
      cfg.task = math.tointeger(tonumber(value(a)))
      if not cfg.task then die("--task expects a task number") end
    elseif a == "--demon" then cfg.demon = value(a)
    elseif a == "--slurm" or a == "--partition" or a == "--time" or a == "--cpus-per-task" then
      M.parse_slurm(cfg, a, a ~= "--slurm" and value(a))
    elseif a == "--quiet" or a == "-q" then cfg.quiet = true
    elseif a == "--help" or a == "-h" then cfg.help = true
    elseif a:sub(1, 1) == "-" then die("unknown option '" .. a .. "'")
    elseif not cfg.script then cfg.script = a
    else die("unexpected argument '" .. a .. "'") end
    i = i + 1
  end
  if cfg.help then return cfg end
  if not cfg.script then die("no script given") end
  M.check_slurm(cfg)
  cfg.seeds = cfg.seeds or { 1 }
  cfg.out = cfg.out or ("out/sweep-" .. (cfg.script:match("([^/]+)%.lua$") or "runs"))
  return cfg
end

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
  add("--task", tostring(i), true)
  return words
end

-- The program and arguments of task i, for the job manager.
local function task_argv(cfg, i)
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

-- ** The record of a sweep (DIR/sweep.txt) ******************************************

local function describe(cfg)
  local lines = { "script = " .. (cfg.script:match("[^/]+$") or cfg.script) }
  for _, kv in ipairs(cfg.set) do lines[#lines + 1] = "set " .. kv[1] .. " = " .. kv[2] end
  return table.concat(lines, "\n")
end

local function check_folder(cfg)
  mkdir(cfg.out .. "/logs")
  local path = cfg.out .. "/sweep.txt"
  local want = describe(cfg)
  local f, have = io.open(path, "r"), nil
  if f then
    have = f:read("a")
    f:close()
    local fixed = have:gsub("\n# .*$", ""):gsub("\n+$", "")
    if fixed ~= want then
      error("sweep: " .. cfg.out .. " holds another sweep (see its sweep.txt):\n" .. fixed ..
            "\nthis one is:\n" .. want .. "\nuse another --out", 0)
    end
  end
  local text = { want, "\n# grid:" }
  for _, g in ipairs(cfg.grid) do text[#text + 1] = " " .. g[1] .. "=" .. table.concat(g[2], ",") end
  text[#text + 1] = " seeds=" .. table.concat(cfg.seeds, ",") .. "\n"
  text = table.concat(text)
  if text == have then return end     -- nothing to write (the folder may be read-only)
  -- every task of a sweep run by GNU parallel writes it: each through its
  -- own temporary file
  local ok, err = atomic.write(path, text)
  if not ok then error("sweep: " .. err, 0) end
end

-- ** One task, in this process ******************************************************

local function token()
  local f = io.open("/proc/self/stat", "r")
  local pid = f and f:read("*n")
  if f then f:close() end
  return tostring(pid or math.random(1, 1e9)) .. "-" .. tostring(os.time())
end

-- A script may write side files beside its result: out .. "." .. EXT
-- (EXT letters, digits, underscores), e.g. point.lua's .joint and
-- .series.  They become DIR/NAME.EXT, renamed before the result is
-- stored, so that a result never stands without its side files (a task
-- whose result is missing runs again, and writes them again).
local function side_files(tmp)
  local dir, base = tmp:match("^(.*)/([^/]*)$")
  local list = {}
  for _, name in ipairs(sys.list(dir) or {}) do
    local ext = name:sub(1, #base + 1) == base .. "." and name:sub(#base + 2)
    if ext and ext:match("^[%w_]+$") then list[#list + 1] = { path = dir .. "/" .. name, ext = ext } end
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

local function run_task(cfg, task)
  local final = result_path(cfg, task)
  if exists(final) then
    if not cfg.quiet then io.stderr:write("sweep: ", task.name, ": done already\n") end
    return true
  end
  mkdir(cfg.out .. "/logs")
  local tmp = cfg.out .. "/logs/" .. task.name .. "." .. token() .. ".run"
  local params, args = {}, {}
  local function put(k, v)
    params[k] = tonumber(v) or v
    args[#args + 1] = k .. "=" .. v
  end
  for _, kv in ipairs(cfg.set) do put(kv[1], kv[2]) end
  for _, kv in ipairs(task.values) do put(kv[1], kv[2]) end
  put("seed", tostring(task.seed))
  put("out", tmp)
  local saved_arg, saved_params = arg, demon.params
  demon.params = params
  arg = { [0] = cfg.script }
  for i, a in ipairs(args) do arg[i] = a end
  local chunk, err = loadfile(cfg.script)
  local ok = chunk ~= nil
  if ok then ok, err = xpcall(chunk, demon.errorhandler, table.unpack(args)) end
  arg, demon.params = saved_arg, saved_params
  collectgarbage()
  if not ok then
    os.remove(tmp)
    remove_side_files(tmp)
    io.stderr:write("sweep: ", task.name, ": ", tostring(err), "\n")
    return false
  end
  local f = io.open(tmp, "r")
  if not f then
    io.stderr:write("sweep: ", task.name, ": the script wrote no result to out=", tmp, "\n")
    return false
  end
  local body = f:read("a")
  f:close()
  local moved, why = move_side_files(cfg, task, tmp)
  if not moved then
    os.remove(tmp)
    io.stderr:write("sweep: ", task.name, ": ", why, "\n")
    return false
  end
  local line = {}
  for _, kv in ipairs(task.values) do line[#line + 1] = kv[1] .. "=" .. kv[2] end
  line[#line + 1] = "seed=" .. task.seed
  local written, err = atomic.write(final, "# sweep = " .. table.concat(line, " ") .. "\n" .. body)
  os.remove(tmp)
  if not written then
    io.stderr:write("sweep: ", task.name, ": ", err, "\n")
    return false
  end
  return true
end

-- ** The job manager ************************************************************

-- Start task t, its output into its log; it leads a process group of
-- its own (demon.sys), so that stopping it stops whatever it started.
local function launch(cfg, t)
  local log = cfg.out .. "/logs/" .. t.name .. ".log"
  local pid, err = sys.spawn(task_argv(cfg, t.index), { log = log })
  if not pid then error("sweep: " .. t.name .. ": " .. err, 0) end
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

-- Run every missing task, cfg.jobs at a time.  Returns the number that
-- failed.
function M.run(given)
  -- a normalised copy: values as text, fixed values as a sorted list
  local cfg = {}
  for k, v in pairs(given) do cfg[k] = v end
  cfg.grid, cfg.seeds, cfg.set = {}, {}, {}
  for _, g in ipairs(given.grid or {}) do
    local list = {}
    for i, v in ipairs(g[2]) do list[i] = type(v) == "number" and number_text(v) or tostring(v) end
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
  check_folder(cfg)
  local tasks = M.tasks(cfg)
  local todo = {}
  for _, t in ipairs(tasks) do if not exists(result_path(cfg, t)) then todo[#todo + 1] = t end end
  local jobs = cfg.jobs or sys.cores()
  local total, skipped = #tasks, #tasks - #todo
  local tty = os.execute("test -t 2") == true
  local function say(s, always)
    if cfg.quiet and not always then return end
    if tty then io.stderr:write("\r\27[K", s) else io.stderr:write(s, "\n") end
    io.stderr:flush()
  end
  if not cfg.quiet then
    io.stderr:write(string.format("sweep: %d tasks in %s, %d done already, %d to run, %d at a time\n",
                                  total, cfg.out, skipped, #todo, jobs))
  end
  local running, next_task, done, failed = {}, 1, 0, 0
  local start, shown = os.time(), -1
  local function progress()
    if not tty and shown == done then return end    -- a log: one line per run done
    shown = done
    local el = os.time() - start
    local rate = done > 0 and done / math.max(el, 1) or 0
    local left = rate > 0 and (#todo - done) / rate or math.huge
    say(string.format("sweep: %d/%d done (%d skipped, %d failed), %d running, %.1f runs/min, %s left",
                      skipped + done, total, skipped, failed, #running, rate * 60,
                      done == #todo and "0 s" or duration(left)))
  end
  -- running[k] ended with code (128 + the signal if a signal killed it)
  local function ended(k, code, signal)
    local r = table.remove(running, k)
    done = done + 1
    if code == 0 and exists(result_path(cfg, r.task)) then return end
    failed = failed + 1
    local why = reason(r.log, r.task.name)
    say(string.format("sweep: %s failed (%s)%s; see %s\n", r.task.name,
                      signal and ("killed by " .. signal) or ("exit " .. code), why and (": " .. why) or "",
                      r.log), true)
  end
  local ok, err = pcall(function()
    while next_task <= #todo or #running > 0 do
      while #running < jobs and next_task <= #todo do
        running[#running + 1] = launch(cfg, todo[next_task])
        next_task = next_task + 1
      end
      progress()
      local pids = {}
      for k, r in ipairs(running) do pids[k] = r.pid end
      -- asleep until a run ends (on a terminal at most a second, for the
      -- progress line's clock); Ctrl-C and SIGTERM raise "interrupted"
      local pid, code, signal = sys.wait(pids, tty and 1 or nil)
      if pid then
        for k, r in ipairs(running) do if r.pid == pid then ended(k, code, signal) break end end
      elseif code then
        error("sweep: " .. code, 0)
      end
    end
  end)
  if not ok then
    for _, r in ipairs(running) do sys.kill(r.pid, "TERM") end
    if tty then io.stderr:write("\n") end
    error(err, 0)
  end
  progress()
  if tty and not cfg.quiet then io.stderr:write("\n") end
  return failed
end

-- Every result of a sweep folder: { path, values = { key = number or
-- string, ..., seed = n } }, from each file's `# sweep =` line.
function M.results(dir)
  local list = {}
  for _, name in ipairs(sys.list(dir) or {}) do
    if name:match("%.dat$") then
      local path = dir .. "/" .. name
      local f = io.open(path, "r")
      local first = f and f:read("*l")
      if f then f:close() end
      local spec = first and first:match("^# sweep = (.*)$")
      if spec then
        local values, order = {}, {}
        for k, v in spec:gmatch("([%w_]+)=(%S+)") do
          values[k] = tonumber(v) or v
          order[#order + 1] = k
        end
        list[#list + 1] = { path = path, values = values, order = order, name = name }
      end
    end
  end
  return list
end

-- ** merge ********************************************************************

-- One table of every result in dir: the sweep's values (grid, seed) as
-- the first columns, then each file's own columns, one block per file
-- (run) in the order of the values; the header keeps the parameters
-- common to all files.
function M.merge(dir, out)
  if not exists(dir .. "/.") then                 -- DIR/. opens only in a folder
    if exists(dir) then error("merge: " .. dir .. " is not a folder", 0) end
    error("merge: no such folder: " .. dir, 0)
  end
  local res = M.results(dir)
  if #res == 0 then error("merge: no sweep results (*.dat with a '# sweep =' line) in " .. dir, 0) end
  local tables, keys = {}, res[1].order
  for i, r in ipairs(res) do
    tables[i] = columns.read(r.path)
    if table.concat(r.order, " ") ~= table.concat(keys, " ") then
      error("merge: " .. r.name .. " has values " .. table.concat(r.order, ",") .. ", not " ..
            table.concat(keys, ","), 0)
    end
    if table.concat(tables[i].names, " ") ~= table.concat(tables[1].names, " ") then
      error("merge: " .. r.name .. " has other columns than " .. res[1].name, 0)
    end
  end
  local common = {}
  for _, k in ipairs(tables[1].order) do
    local v, same = tables[1].params[k], true
    if k ~= "sweep" then
      for i = 2, #tables do
        if tostring(tables[i].params[k]) ~= tostring(v) then same = false break end
      end
      local in_keys = false
      for _, g in ipairs(keys) do if g == k then in_keys = true end end
      if same and not in_keys then common[#common + 1] = { k, v } end
    end
  end
  local names = {}
  for _, k in ipairs(keys) do names[#names + 1] = k end
  for _, n in ipairs(tables[1].names) do names[#names + 1] = n end
  local sf = io.open(dir .. "/sweep.txt", "r")
  local script = sf and sf:read("*l")
  if sf then sf:close() end
  local title = "demon merge of " .. #res .. " runs in " .. dir .. (script and (" (" .. script .. ")") or "")
  local header = { title = title, params = common, names = names }
  local w
  if out then w = columns.open(out, header)
  else
    io.write(columns.header(header))
    w = { row = function(_, r)
      local parts = {}
      for i, v in ipairs(r) do parts[i] = type(v) == "number" and (math.type(v) == "integer" and string.format("%d", v) or string.format("%.10g", v)) or tostring(v) end
      io.write(table.concat(parts, " "), "\n")
    end, blank = function() io.write("\n") end, close = function() end }
  end
  -- files in the order of their values (numbers numerically)
  local order = {}
  for i = 1, #res do order[i] = i end
  table.sort(order, function(a, b)
    for _, k in ipairs(keys) do
      local x, y = res[a].values[k], res[b].values[k]
      if x ~= y then
        if type(x) == "number" and type(y) == "number" then return x < y end
        return tostring(x) < tostring(y)
      end
    end
    return false
  end)
  -- one block per run, two blank lines between blocks: gnuplot's
  -- `index K` is run K (from 0); numpy.loadtxt skips blank lines
  local rows = 0
  for n, i in ipairs(order) do
    if n > 1 then w:blank() w:blank() end
    for _, row in ipairs(tables[i].rows) do
      local r = {}
      for _, k in ipairs(keys) do r[#r + 1] = res[i].values[k] end
      for _, v in ipairs(row) do r[#r + 1] = v end
      w:row(r)
      rows = rows + 1
    end
  end
  w:close()
  return #res, rows
end

-- ** --slurm: the missing tasks as one Slurm job array (lua/slurm.lua) *******

-- --slurm and the sbatch options it passes through.
function M.parse_slurm(cfg, opt, v)
  if opt == "--slurm" then cfg.slurm = true
  elseif opt == "--partition" then
    if not v:match("^[%w_.-]+$") then die("--partition expects a partition name, got '" .. v .. "'") end
    cfg.partition = v
  elseif opt == "--time" then
    if not require("demon.slurm").valid_time(v) then
      die("--time expects a Slurm time limit (MINUTES, HH:MM:SS, DAYS-HH:MM or UNLIMITED), got '" .. v .. "'")
    end
    cfg.time = v
  else
    cfg.cpus_per_task = math.tointeger(tonumber(v))
    if not cfg.cpus_per_task or cfg.cpus_per_task < 1 then die("--cpus-per-task expects a whole number >= 1, got '" .. v .. "'") end
  end
end

function M.check_slurm(cfg)
  local passed = cfg.partition and "--partition" or cfg.time and "--time" or cfg.cpus_per_task and "--cpus-per-task"
  if passed and not cfg.slurm then die(passed .. " is an option of --slurm") end
  if cfg.slurm and (cfg.list or cfg.task) then die("--slurm submits the tasks: it does not go with --tasks or --task") end
end

-- Submit the tasks without a result; the job id on standard output.
function M.submit_slurm(cfg)
  check_folder(cfg)
  local tasks, todo = M.tasks(cfg), {}
  for _, t in ipairs(tasks) do if not exists(result_path(cfg, t)) then todo[#todo + 1] = t end end
  if #todo == 0 then
    io.stderr:write(string.format("sweep: %d tasks in %s, all done already: nothing to submit\n", #tasks, cfg.out))
    return 0
  end
  local id, why = require("demon.slurm").submit(cfg, todo, #tasks, M.task_command)
  if not id then
    io.stderr:write("demon sweep --slurm: ", why, "\n")
    return 1
  end
  print(id)
  if not cfg.quiet then
    io.stderr:write(string.format("sweep: %d tasks in %s, %d done already: %d submitted as Slurm job %s; " ..
                                  "logs %s/logs/slurm-%s_I.log; once it has ended: demon merge %s\n",
                                  #tasks, cfg.out, #tasks - #todo, #todo, id, cfg.out, id, cfg.out))
  end
  return 0
end

-- ** Entry points (src/main.c: demon sweep, demon merge) *********************

local function sweep_main(args)
  local ok, cfg = pcall(M.parse, args)
  if not ok then
    if type(cfg) == "table" and cfg.usage_error then
      io.stderr:write("demon sweep: ", cfg.usage_error, "\n", usage)
      return 2
    end
    error(cfg, 0)
  end
  if cfg.help then io.write(usage) return 0 end
  if cfg.list then
    for i = 1, #M.tasks(cfg) do print(M.task_command(cfg, i)) end
    return 0
  end
  if cfg.slurm then return M.submit_slurm(cfg) end
  if cfg.task then
    local tasks = M.tasks(cfg)
    if cfg.task < 1 or cfg.task > #tasks then
      io.stderr:write(string.format("demon sweep: --task %d: there are tasks 1 to %d\n", cfg.task, #tasks))
      return 2
    end
    check_folder(cfg)
    return run_task(cfg, tasks[cfg.task]) and 0 or 1
  end
  return M.run(cfg) == 0 and 0 or 1
end

local function merge_main(args)
  local dir, out
  local i = 1
  while i <= #args do
    if args[i] == "-o" or args[i] == "--out" then i = i + 1; out = args[i]
    elseif args[i] == "--help" or args[i] == "-h" then io.write(usage) return 0
    elseif not dir then dir = args[i]
    else io.stderr:write("demon merge: unexpected argument '", args[i], "'\n") return 2 end
    i = i + 1
  end
  if not dir then io.stderr:write("demon merge: no folder given\n", usage) return 2 end
  local files, rows = M.merge(dir, out)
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
