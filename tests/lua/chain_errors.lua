-- SPDX-License-Identifier: GPL-3.0-or-later
-- chain_errors.lua — demon.chain refuses bad input with a message that
-- names the list, the index (or state) and what was expected.

local chain = require "demon.chain"

local test = require "testlib"
local refused = test.fails_plain

-- a 1-D chain of 4 states and a 2-D one of 2 x 3
local function ones(n) local t = {} for k = 1, n do t[k] = 1 end return t end
local function line(patch)
  local spec = { n1 = 3, up1 = { 1, 1, 1, 0 }, down1 = { 0, 1, 1, 1 } }
  for k, v in pairs(patch) do spec[k] = v end
  return chain.new(spec)
end

refused("chain.new: up1[2], state (1, 0): expected a finite rate >= 0, got -1", line, { up1 = { 1, -1, 1, 0 } })
refused("chain.new: down1[3], state (2, 0): expected a finite rate >= 0, got nan", line, { down1 = { 0, 1, 0 / 0, 1 } })
refused("chain.new: up1[4], state (3, 0): expected a finite rate >= 0, got inf", line, { up1 = { 1, 1, 1, math.huge } })
refused("chain.new: up1[4], state (3, 0): the jump leaves the lattice, so its rate must be 0, got 2", line, { up1 = { 1, 1, 1, 2 } })
refused("chain.new: down1[1], state (0, 0): the jump leaves the lattice", line, { down1 = { 1, 1, 1, 1 } })
refused("chain.new: up1: expected 4 rates ((n1+1)(n2+1)), got 3", line, { up1 = { 1, 1, 1 } })
refused("chain.new: down1[2]: expected a number, got string '1'", line, { down1 = { 0, "1", 1, 1 } })
refused("chain.new: up1: expected a list of rates", line, { up1 = 5 })
refused("chain.new: n1: expected an integer", chain.new, { n1 = 1.5, up1 = {}, down1 = {} })
refused("chain.new: (n1+1)(n2+1) = 100020001.0: more than 1e7 states", chain.new, { n1 = 10000, n2 = 10000 })
refused("unknown key 'up3'", line, { up3 = {} })
refused("chain.new: give rates (a function) or the lists", line, { rates = function() return 0, 0 end })
refused("chain.new: up2: expected a list of rates", chain.new, { n1 = 1, n2 = 2, up1 = ones(6), down1 = ones(6) })
refused("chain.new: result 3 of rates(0, 1): expected a number, got string 'x'", chain.new,
        { n1 = 1, n2 = 1, rates = function(i, j) return 0, 0, j == 1 and "x" or 0, 0 end })
refused("chain.new: up2[2], state (0, 1): the jump leaves the lattice", chain.new,
        { n1 = 1, n2 = 1, rates = function(i, j) return 1 - i, i, 1, j end })
refused("chain.new: jlo and jhi: give both or neither", chain.new,
        { n1 = 1, n2 = 1, rates = function(i, j) return 1 - i, i, 1 - j, j end, jlo = { 0, 0 } })
refused("chain.new: jhi[2]: expected an integer in [0, 1], got 2", chain.new,
        { n1 = 1, n2 = 1, rates = function(i, j) return 1 - i, i, 1 - j, j end, jlo = { 0, 0 }, jhi = { 1, 2 } })
refused("jhi[1] (layer i = 0): expected jlo[1] = 1 .. 1, got 0", chain.new,
        { n1 = 1, n2 = 1, rates = function(i, j) return 1 - i, i, 1 - j, j end, jlo = { 1, 0 }, jhi = { 0, 1 } })

-- questions a chain cannot answer
local c = line {}
refused("chain:mfpt: target: expected 4 booleans ((n1+1)(n2+1)), got 2", c.mfpt, c, { true, false })
refused("chain:mfpt: target[2]: expected true or false, got 1", c.mfpt, c, { true, 1, false, false })
refused("chain:mfpt: the target holds no state of the windows", c.mfpt, c, function() return false end)
local stuck = line { up1 = { 1, 0, 1, 0 } }             -- (1) cannot go up to (2)
refused("chain:stationary: the chain is not irreducible on its windows: state (2, 0) cannot be reached from state (0, 0)",
        stuck.stationary, stuck)
-- neighbouring layers 1e608 apart are fine (log pi holds them); the two
-- states of one layer 1e608 apart are not
local steep = chain.new { n1 = 1, rates = function(i) return (1 - i) * 1e308, i * 1e-300 end }
local logpi = steep:stationary { log = true }
test.near(logpi[1], math.log(1e-300) - math.log(1e308), 1e-12 * 1400, "layers 1e608 apart: log pi[1]")
test.eq(logpi[2], 0, "layers 1e608 apart: log pi[2]")
local flat = chain.new { n1 = 0, n2 = 1, rates = function(i, j) return 0, 0, (1 - j) * 1e308, j * 1e-300 end }
refused("chain:stationary: the stationary law spans more than the range of a double inside layer i = 0", flat.stationary, flat)
refused("chain:mfpt: the target cannot be reached from state (0, 0)", stuck.mfpt, stuck, function(i) return i == 3 end)
refused("chain:residence: the sets A and B share state (1, 0)", c.residence, c,
        function(i) return i >= 1 end, function(i) return i <= 1 end)
refused("chain:entrance: the starting law at state (1, 0): expected a finite weight >= 0, got -1",
        c.entrance, c, function(i) return i == 3 end, { 1, -1, 0, 0 })
refused("chain:entrance: the starting law has no weight", c.entrance, c, function(i) return i == 3 end, { 0, 0, 0, 0 })
refused("chain:sample: start: expected a state { i, j }", c.sample, c, { start = 0, time = 1, step = 1 })
refused("chain:sample: start[1]: expected an integer in [0, 3], got 4", c.sample, c, { start = { 4, 0 }, time = 1, step = 1 })
refused("chain:sample: time: expected a number > 0", c.sample, c, { start = { 0, 0 }, time = -1, step = 1 })
refused("chain:sample: time/step = 1000000000.0: more than 1e8 samples", c.sample, c, { start = { 0, 0 }, time = 1e9, step = 1 })
refused("chain:sample: the walk made more than 10 jumps", c.sample, c,
        { start = { 0, 0 }, time = 1e6, step = 1e5, max_jumps = 10 })
refused("chain:passage: count: expected an integer in [1, 100000000], got 0", c.passage, c,
        { start = { 0, 0 }, target = function(i) return i == 3 end, count = 0 })
local windowed = chain.new { n1 = 1, n2 = 2, rates = function(i, j) return 1 - i, i, j < 2 and 1 or 0, j end,
                             jlo = { 0, 1 }, jhi = { 1, 2 } }
refused("chain:sample: start: (0, 2) is outside the windows jlo..jhi", windowed.sample, windowed,
        { start = { 0, 2 }, time = 1, step = 1 })
c:close()
refused("attempt to use a closed demon.chain", c.stationary, c)

test.done()
