-- SPDX-License-Identifier: GPL-3.0-or-later
-- slurm_array.lua — demon.slurm's pieces that need no cluster (the rest,
-- a real job array, is tests/cli/slurm.sh):
--  * array_list: the task numbers as sbatch's --array list, consecutive
--    numbers joined into ranges, and the list expands back to exactly the
--    numbers given (checked on every subset of 1..10);
--  * valid_time: the --time forms sbatch takes, and nothing else.

local slurm = require "demon.slurm"

local function expand(list)
  local out = {}
  for part in list:gmatch("[^,]+") do
    local a, b = part:match("^(%d+)%-(%d+)$")
    if a then
      assert(tonumber(a) < tonumber(b), "a range of one in " .. list)
      for i = tonumber(a), tonumber(b) do out[#out + 1] = i end
    else
      out[#out + 1] = assert(math.tointeger(tonumber(part)), "not a number: " .. part)
    end
  end
  return out
end

assert(slurm.array_list { 1, 2, 3, 4 } == "1-4")
assert(slurm.array_list { 4 } == "4")
assert(slurm.array_list { 1, 2, 3, 5 } == "1-3,5")
assert(slurm.array_list { 2, 4, 5, 9, 10, 11 } == "2,4-5,9-11")

-- Every subset of 1..10: the list round-trips, and it has one part per run
-- of consecutive numbers.
for mask = 1, (1 << 10) - 1 do
  local set, runs = {}, 0
  for i = 1, 10 do
    if mask & (1 << (i - 1)) ~= 0 then
      set[#set + 1] = i
      if i == 1 or mask & (1 << (i - 2)) == 0 then runs = runs + 1 end
    end
  end
  local list = slurm.array_list(set)
  local back = expand(list)
  assert(#back == #set, list)
  for k = 1, #set do assert(back[k] == set[k], list) end
  local _, commas = list:gsub(",", "")
  assert(commas + 1 == runs, list .. ": " .. runs .. " runs")
end

for _, t in ipairs { "30", "0", "30:00", "2:00:00", "1-12", "1-12:30", "1-12:30:00", "UNLIMITED", "INFINITE" } do
  assert(slurm.valid_time(t), t .. " is a valid --time")
end
for _, t in ipairs { "", "1h", "-5", "1:2:3:4", "1-", "1-2-3", "12:", "unlimited ", "1.5" } do
  assert(not slurm.valid_time(t), t .. " is not a valid --time")
end
print("slurm_array: ok")
