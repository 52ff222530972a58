-- SPDX-License-Identifier: GPL-3.0-or-later
-- slurm.lua — `demon sweep SCRIPT ... --slurm`: the tasks of a sweep whose
-- results are missing, submitted to Slurm as one job array, one array task
-- per (grid point, seed), numbered as the sweep numbers its tasks (the lines
-- of --tasks).  Each array task runs `demon sweep ... --task I`, which
-- stores its result in DIR as the local job manager does, so that a sweep
-- run by Slurm gives the same files, bit for bit, as one run here, and a
-- sweep cut short (scancel, a time limit, a lost node) is resumed by
-- submitting it again (refused while the last array, DIR/logs/slurm.job, is
-- still in squeue).  The batch script is DIR/logs/sweep.sbatch; the log of
-- array task I of job J is DIR/logs/slurm-J_I.log (Slurm's own messages, a
-- time limit or a cancel, included).
--
--   local slurm = require "demon.slurm"
--   slurm.array_list{ 1, 2, 3, 5 }            --> "1-3,5"
--   slurm.valid_time("1-12:00")               --> true
--   slurm.submit(cfg, todo, total, command)   --> job id, or nil and why
--   slurm.named                                 the sbatch options passed by name

local M = {}

-- sbatch's options that `demon sweep --slurm` passes by name (--account A,
-- ...), besides --partition, --time and --cpus-per-task; any other goes
-- through --sbatch-arg=--OPTION=VALUE, as it is.
M.named = { "account", "qos", "mem", "constraint" }

local function quote(s) return "'" .. tostring(s):gsub("'", "'\\''") .. "'" end

-- Task numbers (ascending) as a Slurm --array list, runs of consecutive
-- numbers as ranges: a resumed sweep's few missing tasks stay a short list.
function M.array_list(indices)
  local parts, i = {}, 1
  while i <= #indices do
    local j = i
    while j < #indices and indices[j + 1] == indices[j] + 1 do j = j + 1 end
    parts[#parts + 1] = j > i and (indices[i] .. "-" .. indices[j]) or tostring(indices[i])
    i = j + 1
  end
  return table.concat(parts, ",")
end

-- The time limits sbatch --time takes: MINUTES, MINUTES:SECONDS,
-- HOURS:MINUTES:SECONDS, DAYS-HOURS[:MINUTES[:SECONDS]], or no limit.
local time_forms = { "^%d+$", "^%d+:%d+$", "^%d+:%d+:%d+$", "^%d+%-%d+$", "^%d+%-%d+:%d+$", "^%d+%-%d+:%d+:%d+$" }

function M.valid_time(s)
  if s == "UNLIMITED" or s == "INFINITE" then return true end
  for _, form in ipairs(time_forms) do if s:match(form) then return true end end
  return false
end

-- The batch script: every array task runs its own task of the sweep,
-- named first in its log.  command is the sweep's task command with the
-- array index in place of the task number.
local function batch_script(cfg, todo, total, command)
  local lines = {
    "#!/bin/sh",
    "# Written by demon sweep --slurm: array task I runs task I of the sweep in " .. cfg.out .. ".",
    'case "$SLURM_ARRAY_TASK_ID" in',
  }
  for _, t in ipairs(todo) do lines[#lines + 1] = "  " .. t.index .. ") name=" .. quote(t.name) .. " ;;" end
  lines[#lines + 1] = "  *) name=unknown ;;"
  lines[#lines + 1] = "esac"
  lines[#lines + 1] = string.format('echo "demon sweep: task $SLURM_ARRAY_TASK_ID of %d ($name), ' ..
                                    'job ${SLURM_ARRAY_JOB_ID}_$SLURM_ARRAY_TASK_ID on $(hostname)"', total)
  lines[#lines + 1] = "exec " .. command
  return table.concat(lines, "\n") .. "\n"
end

local function read_all(path)
  local f = io.open(path, "r")
  if not f then return "" end
  local s = f:read("a")
  f:close()
  os.remove(path)
  return s
end

-- The sbatch command line; the options given are passed through as they are.
local function sbatch_command(cfg, todo, script)
  local indices = {}
  for i, t in ipairs(todo) do indices[i] = t.index end
  local name = "demon-" .. (cfg.script:match("([^/]+)%.lua$") or "sweep")
  local parts = { "sbatch", "--parsable", "--job-name=" .. quote(name),
                  "--array=" .. M.array_list(indices),
                  "--output=" .. quote(cfg.out .. "/logs/slurm-%A_%a.log") }
  if cfg.partition then parts[#parts + 1] = "--partition=" .. quote(cfg.partition) end
  if cfg.time then parts[#parts + 1] = "--time=" .. quote(cfg.time) end
  if cfg.cpus_per_task then parts[#parts + 1] = "--cpus-per-task=" .. cfg.cpus_per_task end
  for _, k in ipairs(M.named) do
    if cfg[k] then parts[#parts + 1] = "--" .. k .. "=" .. quote(cfg[k]) end
  end
  for _, a in ipairs(cfg.sbatch_args or {}) do parts[#parts + 1] = quote(a) end
  parts[#parts + 1] = quote(script)
  return table.concat(parts, " ")
end

-- The job this sweep submitted last (DIR/logs/slurm.job), if squeue still
-- lists a task of it (pending or running): submitting again then would
-- run its tasks twice.  Without squeue (or the record) nothing is known.
local function still_queued(cfg)
  local f = io.open(cfg.out .. "/logs/slurm.job", "r")
  local id = f and f:read("l")
  if f then f:close() end
  if not id or not id:match("^%d+$") then return nil end
  local p = io.popen("squeue -h -j " .. id .. " -t PD,R,S,CF,CG,RQ,RS -o %i 2>/dev/null </dev/null")
  local out = p and p:read("a") or ""
  if p then p:close() end
  if out:match("%d") then return id end
end

-- Submit the tasks todo (of total) of the sweep cfg as one job array;
-- command(cfg, I) is the command of task I.  Returns the job id, or nil
-- and what went wrong (sbatch's own words).  A sweep whose last array is
-- still in the queue is not submitted again.
function M.submit(cfg, todo, total, command)
  local queued = still_queued(cfg)
  if queued then
    return nil, string.format("job %s of this sweep is still pending or running (squeue -j %s): submit again " ..
                              "once it has ended (or scancel %s), so that no task runs twice", queued, queued, queued)
  end
  local script = cfg.out .. "/logs/sweep.sbatch"
  local written, why_not = require("demon.atomic").write(script, batch_script(cfg, todo, total, command(cfg, '"$SLURM_ARRAY_TASK_ID"')))
  if not written then return nil, why_not end
  local err = cfg.out .. "/logs/sbatch.err"
  local p = io.popen(sbatch_command(cfg, todo, script) .. " 2>" .. quote(err) .. " </dev/null")
  local out = p and p:read("a") or ""
  local ok, _, code = true, nil, 0
  if p then ok, _, code = p:close() end
  local why = read_all(err):gsub("%s+$", "")
  if code == 127 then return nil, "sbatch is not installed or not on PATH (Slurm's client: Debian's slurm-client)" end
  if not ok then return nil, "sbatch failed (exit " .. tostring(code) .. "): " .. why end
  local id = out:match("^(%d+)")
  if not id then return nil, "sbatch printed no job id: " .. out .. why end
  require("demon.atomic").write(cfg.out .. "/logs/slurm.job", id .. "\n")   -- for the next submission's check
  return id
end

return M
