-- SPDX-License-Identifier: GPL-3.0-or-later
-- sweep_cost.lua — what a sweep's tasks will cost, said before they run
-- (issue 24): a script that declares its command line with an estimate
-- (demon.args: estimate(o) -> seconds of one core, bytes) is asked, by
-- demon sweep's probe of task 1 (lua/sweep.lua), for every task's; here
-- they are summed into core-hours, the longest task and the most memory,
-- for a local sweep's first line, for the refusal of a sweep of more than
-- 1000 tasks, and for --slurm: the --time and --mem a task would want,
-- and a note where those given are below the estimate.  The estimate is
-- the script's own — point.lua's is N/2 (warm + cpp) collisions at 8e5 a
-- second of one core, as measured on the development machine — and it is
-- said so.
--
--   local cost = require "demon.sweep_cost"
--   cost.of(cfg, todo)            --> { tasks, seconds, longest, bytes } | nil (cfg.estimates from the probe)
--   cost.text(cfg, c)             --> "estimate (point.lua's own, ...): 0.29 core-hours for 44 tasks, ..."
--   cost.local_line(cfg, todo)    --> the line of a local sweep, or nil
--   cost.slurm_lines(cfg, todo)   --> the lines of a submission

local args = require "demon.args"
local sys = require "demon.sys"

local M = {}

-- The cost of the tasks todo, from the estimates the probe read from the
-- script's own declaration (demon.args' estimate): { tasks, seconds (all,
-- of one core), longest, bytes (the most a task needs) }, or nil when the
-- script declares none.
function M.of(cfg, todo)
  if not cfg.estimates then return nil end
  local c = { tasks = 0, seconds = 0, longest = 0, bytes = 0 }
  for _, t in ipairs(todo) do
    local e = cfg.estimates[t.index]
    if e and e.seconds then
      c.tasks, c.seconds = c.tasks + 1, c.seconds + e.seconds
      c.longest, c.bytes = math.max(c.longest, e.seconds), math.max(c.bytes, e.bytes)
    end
  end
  if c.tasks > 0 then return c end
end

local function script_name(cfg) return cfg.script:match("([^/]+)$") or cfg.script end

-- "estimate (point.lua's own): 0.29 core-hours for 44 tasks, the longest about 30 s, at most 30 MB"
function M.text(cfg, c)
  return string.format("estimate (%s's own, from its declared cost): %.2f core-hours (%s of one core) for %d tasks, " ..
                       "the longest about %s, at most %s a task", script_name(cfg), c.seconds / 3600, args.duration(c.seconds), c.tasks,
                       args.duration(c.longest), args.bytes(c.bytes))
end

-- The --time and --mem a task would want: twice the longest estimate
-- (whole minutes, at least 1; a core of the cluster may be slower than the
-- one the script's cost was measured on) and half as much memory again as
-- the most a task needs (whole MB, at least 100M).
local function slurm_advice(c)
  local minutes = math.max(1, math.ceil(2 * c.longest / 60))
  local mb = math.max(100, math.ceil(1.5 * c.bytes / 2 ^ 20))
  return minutes, mb
end

local function minutes_of(time)
  local d, rest = time:match("^(%d+)%-(.*)$")
  local parts = {}
  for x in (rest or time):gmatch("%d+") do parts[#parts + 1] = tonumber(x) end
  if #parts == 0 then return nil end
  local m
  if d then m = tonumber(d) * 1440 + (parts[1] or 0) * 60 + (parts[2] or 0)
  elseif #parts == 1 then m = parts[1]
  elseif #parts == 2 then m = parts[1] + parts[2] / 60
  else m = parts[1] * 60 + parts[2] + parts[3] / 60 end
  return m
end

local function megabytes_of(mem)
  local n, unit = mem:upper():match("^(%d+%.?%d*)([KMGT]?)B?$")
  if not n then return nil end
  return tonumber(n) * ({ K = 1 / 1024, M = 1, [""] = 1, G = 1024, T = 1024 * 1024 })[unit]
end

-- The lines a submission says of its cost: the estimate and what --time
-- and --mem would do, and a note where those given are below it.
function M.slurm_lines(cfg, todo)
  local c = M.of(cfg, todo)
  if not c then
    return { "sweep: no estimate of the cost: " .. script_name(cfg) .. " declares none (demon.args' estimate); " ..
             "time one task first (demon sweep ... --task 1) to choose --time and --mem" }
  end
  local minutes, mb = slurm_advice(c)
  local lines = { "sweep: " .. M.text(cfg, c) ..
                  string.format("; for each task --time %d --mem %dM would do (twice the longest, 1.5 x its memory)", minutes, mb) }
  local given = cfg.time and minutes_of(cfg.time)
  if given and given * 60 < c.longest then
    lines[#lines + 1] = string.format("sweep: note: --time %s is less than the longest task's estimate (%s): " ..
                                      "Slurm will stop such tasks (resubmit with more)", cfg.time,
                                      args.duration(c.longest))
  end
  local mem = cfg.mem and megabytes_of(cfg.mem)
  if mem and mem * 2 ^ 20 < c.bytes then
    lines[#lines + 1] = string.format("sweep: note: --mem %s is less than the most a task needs (%s)", cfg.mem,
                                      args.bytes(c.bytes))
  end
  return lines
end

-- The line a local sweep says of its cost: the estimate, and the wall
-- time on the cores it runs on.
function M.local_line(cfg, todo)
  local c = M.of(cfg, todo)
  if not c then return nil end
  local jobs = math.min(cfg.jobs or sys.cores(), c.tasks)
  return string.format("sweep: %s; about %s on %d core%s", M.text(cfg, c),
                       args.duration(math.max(c.seconds / jobs, c.longest)), jobs, jobs == 1 and "" or "s")
end

return M
