-- SPDX-License-Identifier: GPL-3.0-or-later
-- forged_limits.lua — a forged checkpoint (its checksum right, its data
-- lying) is held to the engine's own limits:
--   * a cell grid finer than the engine makes for its particles (at most
--     4 cells a particle + 64, src/engine/cells.c) is refused before it is
--     allocated, by name: 32768 x 32768 cells for one disk asked for 4 GiB
--     (refused before only after, as finer than the disk), and 80 x 80
--     cells of 1.25 diameters for one disk (6400 cells where the engine
--     makes at most 68);
--   * the running sums of the clock block (the kinetic tensor, the
--     momentum, the mass) must be finite and those of the particles: a NaN
--     kinetic sum loaded before, gave `pressure.xx nan` and switched the
--     collapse guard off; a doubled one, a forged momentum or mass loaded
--     too;
--   * genuine checkpoints still load: a gas after collisions, one under
--     gravity (its sums carried to the present), and the forged file's
--     own genuine original.
local test = require "testlib"

local path = os.tmpname() .. ".demon"
local W, H = 100, 100

-- One disk in a 100 x 100 box, after a few of its wall hits.
local s = demon.new { species = { { name = "a", count = 1 } }, width = W, height = H, seed = 5 }
s:run { time = 10 }
s:save(path)
local genuine = test.slurp(path)

-- The grid block, (cell_size_request, nx, ny, wx, wy), just before the
-- particle count: found by what it must hold.
local grid_at
for at = 65, #genuine - 40 do
  local ok, _, nx, ny, wx, wy, n = pcall(string.unpack, "<d i4 i4 d d i8", genuine, at)
  if ok and nx >= 1 and ny >= 1 and n == 1 and math.abs(nx * wx - W) < 1e-9 * W and
     math.abs(ny * wy - H) < 1e-9 * H then
    grid_at = at
    break
  end
end
assert(grid_at, "the grid block is in the file")
-- The clock block: base, now, rebase_every (32 N + 1024), events since,
-- tc, gravity, kin[4], mom[2], mass.
local rebase = string.find(genuine, string.pack("<I8", 32 * 1 + 1024), grid_at, true)
assert(rebase, "the clock block is in the file")
local clock_at = rebase - 16
local KIN, MOM, MASS = clock_at + 48, clock_at + 80, clock_at + 96

local function put(d, at, fmt, ...)
  local bytes = string.pack(fmt, ...)
  return test.reseal(d:sub(1, at - 1) .. bytes .. d:sub(at + #bytes))
end

local function refused(what, d, why)
  test.spit(path, d)
  test.fails_plain("demon.load: " .. path .. ": " .. why, demon.load, path)
end

local function grid(nx, ny)
  return put(genuine, grid_at + 8, "<i4 i4 d d", nx, ny, W / nx, H / ny)
end
refused("a 32768 x 32768 grid for one disk", grid(32768, 32768),
        "bad cell grid (finer than the engine makes for its particles)")
refused("an 80 x 80 grid of cells wider than the disk", grid(80, 80),
        "bad cell grid (finer than the engine makes for its particles)")

local xx = string.unpack("<d", genuine, KIN)
local px = string.unpack("<d", genuine, MOM)
local m = string.unpack("<d", genuine, MASS)
test.check(xx > 0 and m == 1, "the kinetic sum (%g) and mass (%g) are where they were looked for", xx, m)
local sums = "the running sums (kinetic tensor, momentum, mass) are not those of the particles"
refused("a NaN kinetic sum", put(genuine, KIN, "<d", 0 / 0), "the running sums are not finite")
refused("an infinite mass sum", put(genuine, MASS, "<d", math.huge), "the running sums are not finite")
refused("a doubled kinetic sum", put(genuine, KIN, "<d", 2 * xx), sums)
refused("a kinetic tensor not symmetric", put(genuine, KIN + 8, "<d", 1), sums)
refused("a forged momentum", put(genuine, MOM, "<d", px + 1), sums)
refused("a forged mass", put(genuine, MASS, "<d", 2 * m), sums)

-- Genuine states load, their sums kept to round-off between rebases.
test.spit(path, test.reseal(genuine))
test.eq(demon.load(path):count(), 1, "the genuine file, resealed, loads")
for _, cfg in ipairs {
  { species = { { name = "a", count = 300 } }, packing = 0.3, seed = 6 },
  { species = { { name = "a", count = 200 }, { name = "b", count = 100, mass = 4 } }, packing = 0.2,
    gravity = 0.5, walls = { bottom = { thermal = 1 } }, restitution = 0.9, seed = 7 },
} do
  local g = demon.new(cfg)
  for _ = 1, 7 do
    g:run { collisions = 1234 }                 -- saved between rebases, not at one
    g:save(path)
    local again = demon.load(path)
    test.eq(again:count(), g:count(), "a genuine checkpoint loads")
  end
end

os.remove(path)
test.done()
