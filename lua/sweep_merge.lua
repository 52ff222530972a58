-- SPDX-License-Identifier: GPL-3.0-or-later
-- sweep_merge.lua — the merging half of `demon sweep` (lua/sweep.lua): the
-- results of a sweep folder, and `demon merge`, one table of them all.
--
--   local merge = require "demon.sweep_merge"
--   merge.results(DIR)          --> { { path, name, values = { N =, ..., seed = }, order }, ... }
--   merge.merge(DIR [, FILE])   --> runs, rows (the table to FILE, else standard output)
--   merge.summary(DIR [, FILE]) --> runs, rows (one row per run: its values and header numbers)

local columns = require "demon.columns"
local sys = require "demon.sys"
local exists = require("demon.sweep_plan").exists

local M = {}

local function fail(msg) error("demon.sweep.merge: " .. msg, 0) end

local function first_line(path)
  local f = io.open(path, "r")
  local line = f and f:read("*l")
  if f then f:close() end
  return line
end

-- The values of a result from its `# sweep = K=V ...` line, or nil.
local function sweep_values(line)
  local spec = line and line:match("^# sweep = (.*)$")
  if not spec then return nil end
  local values, order = {}, {}
  for k, v in spec:gmatch("([%w_]+)=(%S+)") do
    values[k] = tonumber(v) or v
    order[#order + 1] = k
  end
  return values, order
end

-- Every result of a sweep folder: { path, values = { key = number or
-- string, ..., seed = n } }, from each file's `# sweep =` line.
function M.results(dir)
  local list = {}
  for _, name in ipairs(sys.list(dir) or {}) do
    if name:match("%.dat$") then
      local path = dir .. "/" .. name
      local values, order = sweep_values(first_line(path))
      if values then list[#list + 1] = { path = path, values = values, order = order, name = name } end
    end
  end
  return list
end

-- The results' tables, each checked to have the values and columns of the first.
local function read_tables(dir, res)
  if #res == 0 then fail("no sweep results (*.dat with a '# sweep =' line) in " .. dir) end
  local tables, keys = {}, res[1].order
  for i, r in ipairs(res) do
    tables[i] = columns.read(r.path)
    if table.concat(r.order, " ") ~= table.concat(keys, " ") then
      fail(r.name .. " has values " .. table.concat(r.order, ",") .. ", not " .. table.concat(keys, ","))
    end
    if table.concat(tables[i].names, " ") ~= table.concat(tables[1].names, " ") then
      fail(r.name .. " has other columns than " .. res[1].name)
    end
  end
  return tables, keys
end

-- The parameters every table shares, but the sweep's own values.
local function common_params(tables, keys)
  local is_key = { sweep = true }
  for _, k in ipairs(keys) do is_key[k] = true end
  local common = {}
  for _, k in ipairs(tables[1].order) do
    local v, same = tables[1].params[k], true
    for i = 2, #tables do
      if tostring(tables[i].params[k]) ~= tostring(v) then same = false break end
    end
    if same and not is_key[k] then common[#common + 1] = { k, v } end
  end
  return common
end

local function number_text(v)
  if type(v) ~= "number" then return tostring(v) end
  return math.type(v) == "integer" and string.format("%d", v) or string.format("%.10g", v)
end

-- Where the rows go: the file out (demon.columns), else standard output.
local function writer(out, header)
  if out then return columns.open(out, header) end
  io.write(columns.header(header))
  return {
    row = function(_, r)
      local parts = {}
      for i, v in ipairs(r) do parts[i] = number_text(v) end
      io.write(table.concat(parts, " "), "\n")
    end,
    blank = function() io.write("\n") end,
    close = function() end,
  }
end

-- The indices of res in the order of their values (numbers numerically).
local function by_values(res, keys)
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
  return order
end

local function check_folder(dir)
  if exists(dir .. "/.") then return end            -- DIR/. opens only in a folder
  if exists(dir) then fail(dir .. " is not a folder") end
  fail("no such folder: " .. dir)
end

-- One table of every result in dir: the sweep's values (grid, seed) as
-- the first columns, then each file's own columns, one block per file
-- (run) in the order of the values; the header keeps the parameters
-- common to all files.
function M.merge(dir, out)
  check_folder(dir)
  local res = M.results(dir)
  local tables, keys = read_tables(dir, res)
  local names = {}
  for _, k in ipairs(keys) do names[#names + 1] = k end
  for _, n in ipairs(tables[1].names) do names[#names + 1] = n end
  local script = first_line(dir .. "/sweep.txt")
  local title = "demon merge of " .. #res .. " runs in " .. dir .. (script and (" (" .. script .. ")") or "")
  local w = writer(out, { title = title, params = common_params(tables, keys), names = names })
  -- one block per run, two blank lines between blocks: gnuplot's
  -- `index K` is run K (from 0); numpy.loadtxt skips blank lines
  local rows = 0
  for n, i in ipairs(by_values(res, keys)) do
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

-- A number as its header gives it, to the last digit that tells it apart
-- (not the %.10g of the table's rows): the summary's values are the runs'.
local function exact(v)
  if math.type(v) == "integer" then return string.format("%d", v) end
  local short = string.format("%.15g", v)
  if tonumber(short) == v then return short end
  return string.format("%.17g", v)
end

-- One row per run (demon merge --summary): the sweep's values, then every
-- number of the run's header (its parameters and its summary: collisions,
-- mean_abs_eps, ...), the names those of the first run's header that every
-- run has as a number; the runs in the order of their values.
function M.summary(dir, out)
  check_folder(dir)
  local res = M.results(dir)
  local tables, keys = read_tables(dir, res)
  local is_key = { sweep = true }
  for _, k in ipairs(keys) do is_key[k] = true end
  local scalars = {}
  for _, k in ipairs(tables[1].order) do
    local all = not is_key[k]
    for i = 1, #tables do
      if not all then break end
      all = type(tables[i].params[k]) == "number"
    end
    if all then scalars[#scalars + 1] = k end
  end
  local names = {}
  for _, k in ipairs(keys) do names[#names + 1] = k end
  for _, k in ipairs(scalars) do names[#names + 1] = k end
  local script = first_line(dir .. "/sweep.txt")
  local title = "demon merge --summary of " .. #res .. " runs in " .. dir .. (script and (" (" .. script .. ")") or "") ..
                "\none row per run: its values, then every number of its header"
  local w = writer(out, { title = title, names = names })
  for _, i in ipairs(by_values(res, keys)) do
    local r = {}
    for _, k in ipairs(keys) do r[#r + 1] = res[i].values[k] end
    for _, k in ipairs(scalars) do r[#r + 1] = exact(tables[i].params[k]) end
    w:row(r)
  end
  w:close()
  return #res, #res
end

return M
