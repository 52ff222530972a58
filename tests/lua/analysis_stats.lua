-- SPDX-License-Identifier: GPL-3.0-or-later
-- analysis_stats.lua — the GSL binding demon.stats: histograms, weighted
-- means, the kernel density estimate, and its argument errors.

local stats = require "demon.stats"

local test = require "testlib"
local check, near = test.check, test.near

-- uniform bins
local h <close> = stats.histogram { lo = 0, hi = 1, bins = 4 }
check(h:bins() == 4, "bins")
check(h:add(0.1) and h:add(0.3, 2) and h:add(0.99), "add in range")
check(h:add(1) == false and h:add(-0.1) == false, "add outside the range")
near(h:sum(), 4, 0, "sum")
near(h:get(1), 1, 0, "bin 1")
near(h:get(2), 2, 0, "bin 2 (weight 2)")
local lo, hi = h:range(2)
near(lo, 0.25, 0, "range lo")
near(hi, 0.5, 0, "range hi")
check(h:find(0.6) == 3 and h:find(1) == nil and h:find(-1) == nil, "find")
near(h:mean(), (0.125 + 2 * 0.375 + 0.875) / 4, 1e-15, "mean of the binned data")
local pdf = h:pdf()
near(pdf[2], 2 / (4 * 0.25), 1e-15, "pdf")
check(#h:edges() == 5 and h:edges()[5] == 1, "edges")
local h2 = stats.histogram { lo = 0, hi = 1, bins = 4 }
h2:add(0.6)
h:pool(h2)
near(h:get(3), 1, 0, "pool")
check(not pcall(h.pool, h, stats.histogram { lo = 0, hi = 2, bins = 4 }), "pool: other bins refused")
h:reset()
near(h:sum(), 0, 0, "reset")
check(tostring(h):match("^demon.histogram: 4 bins") ~= nil, "tostring")

-- given edges
local e = stats.histogram { edges = { 0, 1, 3 } }
e:add(2, 4)
near(e:pdf()[2], 0.5, 1e-15, "pdf with unequal bins")
check(not pcall(stats.histogram, { edges = { 0, 0 } }), "edges must increase")
check(not pcall(stats.histogram, { lo = 1, hi = 0 }), "hi > lo")
check(not pcall(stats.histogram, { lo = 0, hi = 1, bins = 0 }), "bins >= 1")
local ok, msg = pcall(stats.histogram, { lo = 0, hi = 1, bns = 3 })
check(not ok and msg:match("unknown key 'bns'") ~= nil, "unknown key: %s", tostring(msg))
e:close()
check(not pcall(e.add, e, 1), "a closed histogram refuses")

-- means
near(stats.mean { 1, 2, 3 }, 2, 0, "mean")
near(stats.mean({ 1, 2 }, { 1, 3 }), 1.75, 1e-15, "weighted mean")
near(stats.sd { 1, 2, 3 }, 1, 1e-15, "sd (n - 1)")
check(not pcall(stats.mean, {}), "mean of nothing")
check(not pcall(stats.mean, { 1 }, { 1, 2 }), "weights of another length")
check(not pcall(stats.mean, { 1, "x" }), "a non-number")

-- the kernel estimate of one point is the Gaussian; it integrates to 1
local k = stats.kde({ 0 }, 1, { 0, 1 })
near(k[1], 1 / math.sqrt(2 * math.pi), 1e-15, "kde at 0")
near(k[2], math.exp(-0.5) / math.sqrt(2 * math.pi), 1e-15, "kde at 1")
local grid = {}
for i = 0, 400 do grid[#grid + 1] = -2 + i * 0.01 end
local f = stats.kde({ -0.3, 0.2, 0.5 }, 0.1, grid, { 1, 2, 1 })
local integral = 0
for i = 1, #f do integral = integral + f[i] * 0.01 end
near(integral, 1, 1e-6, "kde integrates to 1")
check(not pcall(stats.kde, { 0 }, 0, { 0 }), "bandwidth must be > 0")

test.done()
