-- SPDX-License-Identifier: GPL-3.0-or-later
-- args.lua — checking a command line, for the scripts and for `demon
-- sweep`: a word that is nearly a known one gets a "did you mean", a
-- number is checked, and a refused argument is named in one line with the
-- exit status of a bad command line (2), before any work is done.
--
--   local args = require "demon.args"
--   args.closest("quik", { "quick", "smoke" })       --> "quick" (nil: none is close)
--   args.unknown("mode", "quik", { "quick", "smoke" })
--     --> "unknown mode 'quik' (did you mean 'quick'?)", or "(expected quick, smoke)"
--   local N, ratio = args.positional(arg, {
--     { "N", 1000, "a whole number >= 2", args.whole(2) },
--     { "mass_ratio", 3, "a number > 0", args.positive } })   -- refuses 'abc', a fifth word
--   args.refuse(message)   -- "demon: SCRIPT: message" on stderr, exit status 2

local M = {}

-- The edit distance of two short words (insertions, deletions, changes).
local function distance(a, b)
  if #a > 64 or #b > 64 then return math.huge end
  local row = {}
  for j = 0, #b do row[j] = j end
  for i = 1, #a do
    local diag = row[0]
    row[0] = i
    for j = 1, #b do
      local up = row[j]
      local best = diag + (a:byte(i) == b:byte(j) and 0 or 1)
      if up + 1 < best then best = up + 1 end
      if row[j - 1] + 1 < best then best = row[j - 1] + 1 end
      row[j] = best
      diag = up
    end
  end
  return row[#b]
end

-- The known word nearest to word, if it is a close misspelling (fewer than
-- three edits, and fewer than the known word's length), as demon.new's.
function M.closest(word, known)
  local best, bestd = nil, 3
  for _, k in ipairs(known) do
    local d = distance(word, k)
    if d < bestd and d < #k then best, bestd = k, d end
  end
  return best
end

-- "unknown WHAT 'word' (did you mean 'x'?)", or the list of known words.
function M.unknown(what, word, known)
  local hint = M.closest(word, known)
  if hint then return string.format("unknown %s '%s' (did you mean '%s'?)", what, word, hint) end
  return string.format("unknown %s '%s' (expected %s)", what, word, table.concat(known, ", "))
end

-- The script's name for a message: arg[0] (global) or "demon".
local function script_name()
  local a = rawget(_G, "arg")
  return (type(a) == "table" and a[0]) or "demon"
end

-- Refuse the command line: one line, exit status 2 (nothing has run yet).
function M.refuse(message)
  io.stdout:flush()
  io.stderr:write("demon: ", script_name(), ": ", message, "\n")
  os.exit(2, true)
end

-- Checks for positional: a whole number >= least, a finite number > 0,
-- a finite number >= 0.
function M.whole(least)
  return function(x) return x == math.floor(x) and x < 2 ^ 63 and x >= least end
end
function M.positive(x) return x > 0 and x < math.huge end
function M.nonnegative(x) return x >= 0 and x < math.huge end

-- The positional arguments of a script: spec is a list of { name,
-- default, what, check }; each word given must be a number that passes
-- check (else refused, naming it and what was expected); more words than
-- spec are refused.  Returns the values in order (the default where a
-- word is not given).
function M.positional(arg, spec)
  arg = arg or {}
  if #arg > #spec then
    local names = {}
    for i, s in ipairs(spec) do names[i] = s[1] end
    M.refuse(string.format("unexpected argument '%s' (this script takes at most %d: %s)",
                           arg[#spec + 1], #spec, table.concat(names, " ")))
  end
  local values = {}
  for i, s in ipairs(spec) do
    local word = arg[i]
    if word == nil then values[i] = s[2]
    else
      local v = tonumber(word)
      if not v or v ~= v or not (s[4] == nil or s[4](v)) then
        M.refuse(string.format("argument %d (%s) '%s': expected %s", i, s[1], word, s[3]))
      end
      values[i] = math.tointeger(v) or v
    end
  end
  return table.unpack(values, 1, #spec)
end

return M
