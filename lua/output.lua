-- SPDX-License-Identifier: GPL-3.0-or-later
-- output.lua — files a run writes, never left half-written:
--   local output = require "demon.output"
--
-- output.atomic_write(path, text)   a final file: written under a temporary
--   name beside it, flushed and renamed over it, so `path` always holds
--   either its old contents or all of the new.
-- output.open_series(path, header, opts)   a file of rows written during a
--   run: every row is flushed as it is written, so a run killed at any
--   moment leaves every row written so far, whole.  opts.resume = true
--   keeps what the file holds (for a run resumed from a checkpoint), and
--   opts.keep(line) then says which of its rows to keep (the others, rows
--   written after the checkpoint by a run that was killed, are dropped).
--
-- Neither is available under demon --safe, which writes no files.

local output = {}

local function check_path(fn, path)
  if type(path) ~= "string" or path == "" then
    error(string.format("demon.output.%s: expected a file name, got %s", fn,
                        path == "" and "an empty string" or type(path)), 3)
  end
  if not io or not os.rename then
    error("demon.output." .. fn .. ": not available under demon --safe (a shared script may not write files)", 3)
  end
end

-- Write text to path through a temporary file (demon.atomic: a name no
-- other process uses, flushed to disk, renamed over path, removed if
-- anything fails); returns nothing, raises "demon.output.FN: cannot write
-- PATH: why" on failure, leaving path as it was.
local function write_whole(fn, path, text)
  local ok, err = require("demon.atomic").write(path, text)
  if not ok then error(string.format("demon.output.%s: %s", fn, err), 3) end
end

function output.atomic_write(path, text)
  check_path("atomic_write", path)
  if type(text) ~= "string" then
    error("demon.output.atomic_write: text: expected a string, got " .. type(text), 2)
  end
  write_whole("atomic_write", path, text)
end

-- ** Series ****************************************************************

local series = {}
series.__index = series

local function cell(v)
  if math.type(v) == "integer" then return string.format("%d", v) end
  if type(v) == "number" then return string.format("%.17g", v) end
  return tostring(v)
end

-- series:row(v1, v2, ...): one line, the values separated by spaces
-- (numbers in full precision), flushed.
function series:row(...)
  local n = select("#", ...)
  local cells = {}
  for i = 1, n do cells[i] = cell((select(i, ...))) end
  return self:write(table.concat(cells, " "))
end

-- series:write(line): one line of text as it is (a newline added), flushed.
function series:write(line)
  if not self.file then error("demon.output: write to a closed series " .. self.path, 2) end
  if type(line) ~= "string" then error("demon.output: series:write: expected a string, got " .. type(line), 2) end
  local ok, err = self.file:write(line, "\n")
  if ok then ok, err = self.file:flush() end
  if not ok then error(string.format("demon.output: cannot write %s: %s", self.path, tostring(err)), 2) end
  return self
end

function series:close()
  if self.file then
    self.file:close()
    self.file = nil
  end
end
series.__close = series.close
series.__gc = series.close

local function header_text(header)
  if header == nil then return "" end
  if type(header) == "table" then return "# " .. table.concat(header, " ") .. "\n" end
  if type(header) == "string" then return header:sub(-1) == "\n" and header or header .. "\n" end
  error("demon.output.open_series: header: expected a string or a list of column names, got " .. type(header), 3)
end

-- On resume: the file's header and the rows keep accepts (all, without
-- keep), rewritten whole.  A last line without its newline — a row cut by
-- a kill in the middle of writing it — is dropped.
local function filtered(path, keep)
  local f = io.open(path, "rb")
  if not f then return nil end
  local text = f:read("a")
  f:close()
  local lines = {}
  for line in text:gmatch("([^\n]*)\n") do
    if not keep or line:sub(1, 1) == "#" or keep(line) then lines[#lines + 1] = line .. "\n" end
  end
  return table.concat(lines)
end

function output.open_series(path, header, opts)
  check_path("open_series", path)
  local head = header_text(header)
  opts = opts or {}
  if type(opts) ~= "table" then error("demon.output.open_series: opts: expected a table, got " .. type(opts), 2) end
  for k in pairs(opts) do
    if k ~= "resume" and k ~= "keep" then
      error("demon.output.open_series: opts: unknown key '" .. tostring(k) .. "' (the keys are resume, keep)", 2)
    end
  end
  if opts.keep ~= nil and type(opts.keep) ~= "function" then
    error("demon.output.open_series: opts.keep: expected a function(line) -> boolean", 2)
  end
  local old = opts.resume and filtered(path, opts.keep) or nil
  if old == nil or old == "" then old = head end
  write_whole("open_series", path, old)
  local f, err = io.open(path, "ab")
  if not f then error(string.format("demon.output.open_series: cannot write %s: %s", path, err), 2) end
  return setmetatable({ file = f, path = path }, series)
end

return output
