-- SPDX-License-Identifier: GPL-3.0-or-later
-- watch.lua — the scenario's side of `demon watch`: the seed of demon.new
-- and the checks of what the script returned.  The view (src/tui/script.c)
-- calls it in the script's own Lua state; a script has no need of it.
--
--   local watch = require "demon.watch"
--   local seen = watch.hook_seed(demon, seed)    -- seed: nil, or the one to use
--   ... the script runs; seen.used is the seed its demon.new got (1: the default)
--   local s = watch.scenario(value, own, is_sim)
--   --> { sim =, title =, caption =, keys = { { char =, help =, label =, fn = }, ... } }
--
-- Errors are strings that start with "watch: " and name the field, raised
-- at level 0 (no position: the field is the place).  Not the library's
-- `demon.MODULE.fn: ` style: they are shown in the view's message line,
-- beside the view's own `watch: ` messages (src/tui/script.c), and the
-- longest must fit one line of it.

local M = {}

-- demon.new wrapped: every table it is given gets `seed` (when there is
-- one), and the seed used is kept in the table returned.  A tail call, so
-- that demon.new's errors still point at the script.
function M.hook_seed(demon, seed)
  local seen, new = {}, demon.new
  demon.new = function(t)
    if type(t) == "table" then
      if seed then
        local c = {}
        for k, v in pairs(t) do c[k] = v end
        c.seed = seed
        t = c
      end
      if t.seed == nil then seen.used = 1 else seen.used = t.seed end
    end
    return new(t)
  end
  return seen
end

local function fail(fmt, ...) error("watch: " .. string.format(fmt, ...), 0) end

local function only(t, allowed, what, expected)
  for k in pairs(t) do
    if type(k) ~= "string" or not allowed[k] then
      fail("%s has an unknown key '%s' (expected %s)", what, type(k) == "string" and k or "?", expected)
    end
  end
end

local function optional_string(t, field, where)
  local v = t[field]
  if v ~= nil and type(v) ~= "string" then fail("%s.%s: expected a string", where, field) end
  return v
end

-- The first word of the help, capitalised: "isolate the dense side" -> "Isolate".
local function default_label(help)
  local word = help:match("^[^ ,;:.]*")
  if word == "" then return "Scenario" end
  return word:sub(1, 1):upper() .. word:sub(2)
end

-- keys[ch] = { help =, fn =, label = } or a function, checked.
local function read_key(ch, v, own)
  if type(ch) ~= "string" or #ch ~= 1 then
    fail("keys: each key must be a single character, got '%s'", type(ch) == "string" and ch or type(ch))
  end
  local b = ch:byte()
  if b < 0x21 or b > 0x7e or own.chars:find(ch, 1, true) then
    fail("keys['%s']: that key is one of watch's own (%s)", ch, own.written)
  end
  if type(v) == "function" then
    return { char = ch, help = "the scenario's key " .. ch, label = ch, fn = v }
  end
  local where = string.format("keys['%s']", ch)
  if type(v) ~= "table" then
    fail("%s: expected a function or a table { help = '...', fn = function(sim) ... end }", where)
  end
  for k in pairs(v) do
    if k ~= "help" and k ~= "fn" and k ~= "label" then
      fail("%s: unknown key '%s' (expected help, fn, label)", where, type(k) == "string" and k or "?")
    end
  end
  if type(v.fn) ~= "function" then fail("%s.fn: expected a function (called as fn(sim))", where) end
  local help = optional_string(v, "help", where) or ""
  local label = optional_string(v, "label", where)
  if label == nil or label == "" then label = default_label(help) end
  return { char = ch, help = help, label = label, fn = v.fn }
end

local function read_keys(keys, own)
  if type(keys) ~= "table" then
    fail("keys: expected a table like { i = { help = '...', fn = function(sim) ... end } }")
  end
  local list = {}
  for ch, v in pairs(keys) do list[#list + 1] = read_key(ch, v, own) end
  if #list > own.max then fail("keys: at most %d keys", own.max) end
  table.sort(list, function(a, b) return a.char < b.char end)
  return list
end

-- What the script returned: a demon.sim, or { sim =, title =, caption =,
-- keys = }.  own = { chars = the view's keys, written = the same as
-- words, max = the most keys a scenario may add }; is_sim(v) tells an
-- open demon.sim.
function M.scenario(value, own, is_sim)
  if is_sim(value) then return { sim = value, keys = {} } end
  if type(value) ~= "table" then
    fail("the script returned %s: it must end with `return sim` (a demon.sim) or "
           .. "`return { sim = sim, title = ..., keys = ... }`", value == nil and "nothing" or type(value))
  end
  only(value, { sim = true, title = true, caption = true, keys = true }, "the script's table",
       "sim, title, caption, keys")
  if not is_sim(value.sim) then
    fail("the script's table needs sim = a demon.sim (an open one), got %s", type(value.sim))
  end
  local where = "the script's table"
  return {
    sim = value.sim,
    title = optional_string(value, "title", where),
    caption = optional_string(value, "caption", where),
    keys = value.keys == nil and {} or read_keys(value.keys, own),
  }
end

return M
