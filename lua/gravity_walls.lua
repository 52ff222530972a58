-- SPDX-License-Identifier: GPL-3.0-or-later
-- gravity_walls.lua — walls with windows, and rows or rings of compartments,
-- written as the separator lists demon.new and sim:set take.
--
--   local walls = require "demon.gravity_walls"
--   walls.window{ x = 0.5, at = 0.1, width = 0.05 }           -- one window
--   walls.window{ x = 0.5, at = 20, width = 4, height = 200 } -- the same, in lengths
--   walls.wall{ x = 0.5, openings = { { at = 0, width = 0.02 }, { at = 0.5, width = 0.1 } } }
--   walls.wall{ x = 0.5 }                                     -- shut: floor to ceiling
--   walls.row{ k = 5, at = 0.1, width = 0.05 }                -- 5 compartments in a row
--   walls.row{ k = 5, at = 0.1, width = 0.05, ring = true }   -- 5 in a ring (periodic sides)
--
-- A wall at x is the part of the height not taken by its openings: one
-- separator per stretch of wall between openings (the engine makes one
-- compartment boundary of separators at the same x, and a disk passes only
-- where none is).  Positions are fractions of the box (x of the width, at
-- and width of the height) unless `height` is given, when at and width are
-- lengths.  An opening is [at, at + width]: between the two tips a disk of
-- diameter d passes when width > d (its centre keeps d/2 from each tip).

local M = {}

local function fail(fn, msg) error("demon.gravity_walls." .. fn .. ": " .. msg, 3) end

local function number(fn, t, key, lo, hi, default)
  local v = t[key]
  if v == nil then v = default end
  if type(v) ~= "number" or v ~= v or v < lo or v > hi then
    fail(fn, string.format("%s: expected a number in [%g, %g], got %s", key, lo, hi, tostring(t[key])))
  end
  return v
end

local function known(fn, t, keys)
  for k in pairs(t) do
    if not keys[k] then fail(fn, "unknown key '" .. tostring(k) .. "'") end
  end
end

-- The openings as sorted fractions { {lo, hi}, ... }, checked.
local function openings_of(fn, list, height)
  local scale = height and 1 / height or 1
  local out = {}
  for i, o in ipairs(list) do
    if type(o) ~= "table" then fail(fn, "openings[" .. i .. "]: expected a table { at =, width = }") end
    known(fn, o, { at = true, width = true })
    local top = height or 1
    local at = number(fn, o, "at", 0, top)
    local width = number(fn, o, "width", 0, top)
    if width <= 0 then fail(fn, "openings[" .. i .. "]: width must be > 0") end
    if at + width > top * (1 + 1e-12) then fail(fn, "openings[" .. i .. "]: at + width above the ceiling") end
    out[#out + 1] = { at * scale, math.min(1, (at + width) * scale) }
  end
  table.sort(out, function(a, b) return a[1] < b[1] end)
  for i = 2, #out do
    if out[i][1] <= out[i - 1][2] then fail(fn, "openings overlap or touch: make them one") end
  end
  return out
end

-- Separators for a wall at x with the given openings (fractions).
local function segments(fn, x, open)
  local seps, y = {}, 0
  for _, o in ipairs(open) do
    if o[1] > y then seps[#seps + 1] = { x = x, from = y, to = o[1] } end
    y = o[2]
  end
  if y < 1 then seps[#seps + 1] = { x = x, from = y, to = 1 } end
  if #seps == 0 then fail(fn, "the openings take the whole height: there is no wall") end
  return seps
end

-- wall{ x =, openings = { { at =, width = }, ... }, height = } -> separators.
-- No openings: a shut wall from the floor to the ceiling.
function M.wall(t)
  if type(t) ~= "table" then fail("wall", "expected a table { x =, openings = }") end
  known("wall", t, { x = true, openings = true, height = true })
  local x = number("wall", t, "x", 0, 1)
  if x <= 0 or x >= 1 then fail("wall", "x must be strictly between 0 and 1") end
  local height = t.height and number("wall", t, "height", 0, math.huge)
  return segments("wall", x, openings_of("wall", t.openings or {}, height))
end

-- window{ x =, at =, width =, height = } -> separators: a wall with one
-- opening from at to at + width.
function M.window(t)
  if type(t) ~= "table" then fail("window", "expected a table { x =, at =, width = }") end
  known("window", t, { x = true, at = true, width = true, height = true })
  local x = number("window", t, "x", 0, 1)
  if x <= 0 or x >= 1 then fail("window", "x must be strictly between 0 and 1") end
  if t.at == nil or t.width == nil then fail("window", "at and width are required") end
  local height = t.height and number("window", t, "height", 0, math.huge)
  return segments("window", x, openings_of("window", { { at = t.at, width = t.width } }, height))
end

-- row{ k =, at =, width =, height =, ring = } -> separators for k
-- compartments of equal width, each wall with the same window (no at and
-- width: shut walls).  In a row the k - 1 walls stand at x = j/k; in a
-- ring (the caller makes left and right periodic) the k walls stand at
-- x = (j - 1/2)/k, so that compartment 1 straddles the periodic seam.
function M.row(t)
  if type(t) ~= "table" then fail("row", "expected a table { k =, at =, width = }") end
  known("row", t, { k = true, at = true, width = true, height = true, ring = true })
  local k = t.k
  if math.type(k) ~= "integer" and not (type(k) == "number" and k == math.floor(k)) then
    fail("row", "k: expected an integer >= 1, got " .. tostring(k))
  end
  k = math.tointeger(k)
  if k < 1 then fail("row", "k must be >= 1") end
  if (t.at == nil) ~= (t.width == nil) then fail("row", "give both at and width, or neither (shut walls)") end
  local open = t.at and { { at = t.at, width = t.width } } or {}
  local seps = {}
  local first, last, shift = 1, k - 1, 0
  if t.ring then first, last, shift = 1, k, 0.5 end
  for j = first, last do
    local wall = M.wall{ x = (j - shift) / k, openings = open, height = t.height }
    for _, s in ipairs(wall) do seps[#seps + 1] = s end
  end
  return seps
end

return M
