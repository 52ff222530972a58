-- SPDX-License-Identifier: GPL-3.0-or-later
-- testlib.lua — the preamble the scripts of tests/lua share:
--
--   local test = require "testlib"
--   test.check(cond, fmt, ...)          a law holds (the message names it, with the values)
--   test.near(a, b, tol, what)          |a - b| <= tol, an absolute tolerance
--   test.near_relative(a, b, rel, what) |a - b| <= rel max(1, |a|, |b|)
--   test.eq(a, b, what)                 a == b
--   test.fails(pattern, f, ...)         f(...) raises an error matching the Lua pattern
--   test.fails_plain(text, f, ...)      f(...) raises an error containing the text
--   test.done()                         at the end: an error if any check failed, else a tally
--
-- Each returns whether its check held (fails and fails_plain: the error).
-- And two plain helpers, which raise at once (a test with no file to read
-- cannot go on):
--   test.slurp(path)                    the whole file, bytes as they are
--   test.spit(path, bytes)              the file holds exactly the bytes
--   test.reseal(bytes)                  a checkpoint's bytes with the length and
--                                       checksum of its header made right again
--                                       (for forging its data)
--   test.text(value)                    a value (tables nested, keys sorted) as
--                                       text, every double in %a: two states
--                                       are the same bit for bit when their
--                                       texts are equal
--
-- A failed check does not stop the script: it prints one line
-- "FAIL: file:line: message" and the script goes on, so one run shows every
-- law that broke.  test.done() then raises, and the demon command exits
-- non-zero.  A script that forgets test.done() still fails: tests/CMakeLists.txt
-- fails a test whose output has a line starting "FAIL: ".
--
-- Found by require through LUA_PATH, which tests/CMakeLists.txt sets to this
-- folder; by hand: LUA_PATH='tests/lua/lib/?.lua;;' demon tests/lua/NAME.lua

local M = {}
local checks, failures = 0, 0

-- The place in the test script that asked, `level` frames above the
-- caller, with the lines of the script that led there: "x.lua:30 < x.lua:88"
-- when a helper of the script (line 30) was called at line 88.
local function place(level)
  local info = debug.getinfo(level + 1, "Sl")
  if not info then return "?" end
  local script, lines = info.short_src, {}
  for up = level + 1, level + 8 do
    local frame = debug.getinfo(up, "Sl")
    if not frame or frame.short_src ~= script then break end
    lines[#lines + 1] = string.format("%s:%d", script:match("[^/]*$"), frame.currentline)
  end
  return table.concat(lines, " < ")
end

-- One check: counted, and reported when it fails (the message is made
-- only then: a passing check may have arguments %g cannot print).  `level`
-- is how many frames lie between record and the test script's line, so the
-- functions below keep their frames: no tail calls (`return f(x)` would
-- drop one).
local function record(cond, level, fmt, ...)
  checks = checks + 1
  if not cond then
    failures = failures + 1
    print(string.format("FAIL: %s: %s", place(level + 1), string.format(fmt, ...)))
  end
  return cond
end

function M.check(cond, fmt, ...)
  local ok = record(cond, 2, fmt, ...)
  return ok
end

local function numbers(a, b, what)
  if type(a) == "number" and type(b) == "number" then return true end
  record(false, 3, "%s: not numbers: %s, %s", what, tostring(a), tostring(b))
  return false
end

function M.near(a, b, tol, what)
  if not numbers(a, b, what) then return false end
  local ok = record(math.abs(a - b) <= tol, 2, "%s: got %.17g, expected %.17g +- %.3g (off by %.3g)",
                    what, a, b, tol, math.abs(a - b))
  return ok
end

function M.near_relative(a, b, rel, what)
  if not numbers(a, b, what) then return false end
  local tol = rel * math.max(1, math.abs(a), math.abs(b))
  local ok = record(math.abs(a - b) <= tol, 2,
                    "%s: got %.17g, expected %.17g to %.3g relative (off by %.3g)", what, a, b, rel,
                    math.abs(a - b))
  return ok
end

function M.eq(a, b, what)
  local ok = record(a == b, 2, "%s: got %s, expected %s", what, tostring(a), tostring(b))
  return ok
end

-- f(...) must raise an error that `matches`; returns the error (nil if none).
local function raises(matches, wanted, f, ...)
  local ok, err = pcall(f, ...)
  if ok then
    record(false, 3, "expected an error with %s, got success", wanted)
    return nil
  end
  record(matches(tostring(err)), 3, "expected an error with %s, got '%s'", wanted, tostring(err))
  return err
end

function M.fails(pattern, f, ...)
  local err = raises(function(e) return e:match(pattern) ~= nil end,
                     string.format("/%s/", pattern), f, ...)
  return err
end

function M.fails_plain(text, f, ...)
  local err = raises(function(e) return e:find(text, 1, true) ~= nil end,
                     string.format("%q", text), f, ...)
  return err
end

function M.slurp(path)
  local f <close> = assert(io.open(path, "rb"))
  return f:read("a")
end

function M.spit(path, bytes)
  local f = assert(io.open(path, "wb"))
  assert(f:write(bytes))
  assert(f:close())                   -- a full disk shows here, at the flush
end

-- FNV-1a 64 as src/engine/state.c computes it (Lua's integers wrap modulo
-- 2^64, as the C code's uint64_t).  Its offset basis is 1469598103934665603,
-- one digit short of the published FNV basis: kept, as every checkpoint
-- ever written depends on it.
local FNV_OFFSET, FNV_PRIME = 1469598103934665603, 1099511628211
local function fnv1a(d, h, from)
  h = h or FNV_OFFSET
  local n, i = #d, from or 1
  while i <= n do
    local j = math.min(i + 4095, n)
    local bytes = { d:byte(i, j) }
    for k = 1, #bytes do h = (h ~ bytes[k]) * FNV_PRIME end
    i = j + 1
  end
  return h
end

function M.reseal(d)
  local HEADER = 64
  return d:sub(1, 32) .. string.pack("<I8i8", #d - HEADER, fnv1a(d, nil, HEADER + 1)) .. d:sub(49)
end

local function dump(v, out)
  local t = type(v)
  if t == "number" then
    out[#out + 1] = math.type(v) == "integer" and string.format("%d", v) or string.format("%a", v)
  elseif t == "table" then
    local keys = {}
    for k in pairs(v) do keys[#keys + 1] = k end
    table.sort(keys, function(a, b) return tostring(a) < tostring(b) end)
    out[#out + 1] = "{"
    for _, k in ipairs(keys) do
      out[#out + 1] = tostring(k) .. "="
      dump(v[k], out)
    end
    out[#out + 1] = "}"
  else
    out[#out + 1] = tostring(v)
  end
  return out
end

function M.text(v) return table.concat(dump(v, {}), " ") end

function M.done()
  if failures > 0 then error(string.format("%d of %d checks failed", failures, checks), 0) end
  print(string.format("%s: all %d checks passed", debug.getinfo(2, "S").short_src:match("[^/]*$"),
                      checks))
end

return M
