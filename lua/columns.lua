-- SPDX-License-Identifier: GPL-3.0-or-later
-- columns.lua — data files as whitespace columns under a `#` header.
--
--   local columns = require "demon.columns"
--   columns.write("out/series.dat", {
--     title  = "time series of the asymmetry",
--     params = { { "N", 1000 }, { "ratio", 3 }, { "seed", 1 } },
--     names  = { "per_particle", "time", "eps" },
--     rows   = { { 0, 0, 0.01 }, { 1, 0.7, 0.02 } },
--   })
--   local w = columns.open(path, header) ; w:row{ ... } ; w:close()
--   local t = columns.read(path)   --> t.params.N, t.names, t.rows, t.columns.eps
--
-- The header (LAMMPS `fix ave/time` style): a title line, one line
-- `# key = value` per parameter (demon's version always among them), and
-- last the column names `# a b c`.  gnuplot and numpy.loadtxt read the
-- files as they are.  Every file goes through demon.atomic (a temporary
-- file beside PATH, renamed over it when complete, as
-- demon.output.atomic_write), so a file that exists is whole; a write that
-- fails is an error naming PATH and leaves what PATH held.

local demon = require "demon"
local atomic = require "demon.atomic"

local M = {}

-- Parameters as an ordered list of { key, value } pairs; a plain table is
-- taken in sorted key order.
local function ordered(params)
  if params == nil then return {} end
  if params[1] ~= nil or next(params) == nil then return params end
  local keys = {}
  for k in pairs(params) do keys[#keys + 1] = k end
  table.sort(keys)
  local list = {}
  for _, k in ipairs(keys) do list[#list + 1] = { k, params[k] } end
  return list
end

local function value_text(v)
  if type(v) == "number" then
    if math.type(v) == "integer" then return string.format("%d", v) end
    local short = string.format("%.15g", v)      -- 0.015, not 0.014999999999999999
    if tonumber(short) == v then return short end
    return string.format("%.17g", v)
  end
  if type(v) == "table" then
    local parts = {}
    for i, x in ipairs(v) do parts[i] = value_text(x) end
    return table.concat(parts, ",")
  end
  return tostring(v)
end

function M.header(h)
  local lines = {}
  for line in (h.title or "demon data"):gmatch("[^\n]+") do lines[#lines + 1] = "# " .. line end
  local seen = {}
  for _, kv in ipairs(ordered(h.params)) do
    lines[#lines + 1] = string.format("# %s = %s", kv[1], value_text(kv[2]))
    seen[kv[1]] = true
  end
  if not seen.demon then lines[#lines + 1] = "# demon = " .. demon.version end
  lines[#lines + 1] = "# " .. table.concat(h.names, " ")
  return table.concat(lines, "\n") .. "\n"
end

local function format_row(row, formats, n)
  local parts = {}
  for i = 1, n do
    local v = row[i]
    if v == nil then error("demon.columns.row: row with " .. #row .. " values for " .. n .. " columns", 3) end
    if type(v) == "number" then
      local f = formats and formats[i]
      if f then parts[i] = string.format(f, v)
      elseif math.type(v) == "integer" then parts[i] = string.format("%d", v)
      elseif v ~= v then parts[i] = "nan"
      else parts[i] = string.format("%.10g", v) end
    else
      parts[i] = tostring(v)
    end
  end
  return table.concat(parts, " ")
end

local writer = {}
writer.__index = writer

-- Open PATH for writing (through demon.atomic: a temporary file beside
-- it until close); header = { title, params, names, formats }.
-- formats[i] is an optional string.format pattern for column i.  A write
-- that fails (a full disk, the file size limit) removes the temporary
-- file and raises "demon.columns.FN: cannot write PATH: why": no partial file ever
-- takes PATH's place, and what PATH held is left as it was.
local function cannot_write(self, fn, err, level)
  if self.f then self.f:abandon() end
  self.f = nil
  error("demon.columns." .. fn .. ": " .. err, level + 1)
end

local function put(self, fn, ...)
  local ok, err = self.f:write(...)
  if not ok then cannot_write(self, fn, err, 3) end
end

function M.open(path, header)
  assert(type(header) == "table" and type(header.names) == "table", "demon.columns.open: header.names required")
  local f, err = atomic.open(path)
  if not f then error("demon.columns.open: " .. err, 2) end
  local w = setmetatable({ f = f, path = path, n = #header.names, formats = header.formats, rows = 0 }, writer)
  put(w, "open", M.header(header))
  return w
end

function writer:row(values)
  put(self, "row", format_row(values, self.formats, self.n), "\n")
  self.rows = self.rows + 1
end

-- A blank line (gnuplot: a break between curves of one block).
function writer:blank() put(self, "blank", "\n") end

function writer:flush()
  local ok, err = self.f:flush()
  if not ok then cannot_write(self, "flush", err, 2) end
end

-- Finish the file: on disk, and renamed over PATH.
function writer:close()
  if not self.f then return end
  local f = self.f
  self.f = nil
  local ok, err = f:close()
  if not ok then error("demon.columns.close: " .. err, 2) end
end

-- Give up: PATH stays as it was.
function writer:abandon()
  if self.f then self.f:abandon(); self.f = nil end
end

writer.__close = function(self, e) if e then self:abandon() else self:close() end end

-- Write a whole file: header fields as in open, plus rows (a list of
-- lists) or columns (a list of equally long lists, one per name).  The
-- text goes to disk at once through demon.atomic (lua/output.lua).
function M.write(path, t)
  local parts = { (M.header(t):gsub("\n$", "")) }
  local n = #t.names
  if t.rows then
    for _, r in ipairs(t.rows) do parts[#parts + 1] = format_row(r, t.formats, n) end
  elseif t.columns then
    local row = {}
    for i = 1, #t.columns[1] do
      for j = 1, n do row[j] = t.columns[j][i] end
      parts[#parts + 1] = format_row(row, t.formats, n)
    end
  end
  local ok, err = atomic.write(path, table.concat(parts, "\n") .. "\n")
  if not ok then error("demon.columns.write: " .. err, 2) end
  return path
end

local function parse_value(s)
  local n = tonumber(s)
  if n ~= nil then return n end
  if s:find(",") then
    local list, ok = {}, true
    for item in s:gmatch("[^,]+") do
      local x = tonumber(item)
      if x == nil then ok = false break end
      list[#list + 1] = x
    end
    if ok then return list end
  end
  return s
end

-- Read a file written as above (or any whitespace table with `#`
-- comments).  Returns { title, params = { key = value }, order = { keys },
-- names = { ... }, rows = { {...}, ... }, columns = { name = {...} } }.
-- Values read as numbers where they are numbers; "nan" is NaN.
function M.read(path)
  local f, err = io.open(path, "r")
  if not f then error("demon.columns.read: " .. err, 2) end
  local text = f:read("a")
  f:close()
  local t = { params = {}, order = {}, names = {}, rows = {}, columns = {} }
  local comments = {}
  for line in text:gmatch("([^\n]*)\n?") do
    if line:match("^%s*#") then
      local body = line:gsub("^%s*#%s?", "")
      local k, v = body:match("^([%w_%.%-]+) = (.*)$")
      if k then
        if t.params[k] == nil then t.order[#t.order + 1] = k end
        t.params[k] = parse_value(v)
      else
        comments[#comments + 1] = body
      end
    elseif line:match("%S") then
      local row = {}
      for w in line:gmatch("%S+") do row[#row + 1] = tonumber(w) or (w == "nan" and 0 / 0) or w end
      t.rows[#t.rows + 1] = row
    end
  end
  -- demon ends every row with its newline, the last one too (and writes a
  -- whole file at once, a series a row at a time): a file of demon's
  -- whose text does not end so was cut in the middle of a row, by a full
  -- disk or a killed writer, and its last number may be a shorter one.
  if t.params.demon ~= nil and #text > 0 and text:sub(-1) ~= "\n" then
    error(string.format("demon.columns.read: %s: its last line is cut (no newline at its end): " ..
                        "the file was not written to its end (a full disk, or a writer killed); " ..
                        "drop that line to keep the rest", path), 2)
  end
  t.title = comments[1]
  local last = comments[#comments]
  if last then for name in last:gmatch("%S+") do t.names[#t.names + 1] = name end end
  for j, name in ipairs(t.names) do
    local col = {}
    for i, r in ipairs(t.rows) do col[i] = r[j] end
    t.columns[name] = col
  end
  return t
end

return M
