-- SPDX-License-Identifier: GPL-3.0-or-later
-- analysis_fields.lua — the field measurements of demon.measure on systems
-- whose answers are known:
--  1. a uniform elastic gas: the profiles of each half are flat within
--     their statistical error (from independent blocks of the run);
--  2. the paper's equation of state with alpha = 1 and Henderson's contact
--     value matches the pressure measured in the bins (kinetic part plus
--     collisional transfer), while chi = 1 does not at this density;
--  3. the vibrated box: the height integral of the measured P_yy, per
--     unit width, equals the mean force on the bottom wall;
--  4. snapshots and extended XYZ frames are well formed; the mirrored
--     accumulator keeps the dense side on the left.

local measure = require "demon.measure"
local columns = require "demon.columns"

local test = require "testlib"
local check = test.check

local function mean_sd(list)
  local s, s2 = 0, 0
  for _, v in ipairs(list) do s, s2 = s + v, s2 + v * v end
  local m = s / #list
  return m, math.sqrt(math.max(s2 / #list - m * m, 0) * #list / (#list - 1))
end

-- ** 1 and 2: a periodic elastic gas of two species ***************************
-- Eight independent replicas (seeds 1..8), not blocks of one run: the
-- density of a bin relaxes by diffusion over its own height (~9 diameters,
-- hundreds of collision times), far longer than any block of a short run,
-- so consecutive blocks are correlated and their scatter would understate
-- the error.  Replicas are independent by construction.
do
  local nblocks, ny = 8, 8
  local blocks = {}                      -- blocks[b][iy] = eta of the light species, left half
  local P_meas, P_eos, P_paper = {}, {}, {}
  for b = 1, nblocks do
    local sim = demon.new {
      species = { { name = "heavy", mass = 3, count = 600 }, { name = "light", mass = 1, count = 600 } },
      packing = 0.2, restitution = 1, seed = b,
      walls = { left = "periodic", right = "periodic", bottom = "periodic", top = "periodic" },
    }
    sim:run { per_particle = 20 }
    local acc = measure.fields(sim, { nx = 2, ny = ny })
    sim:run { per_particle = 40, every = 0.5, call = function() acc:sample() end }
    local g = acc:grids()
    local prof = measure.profiles(g)
    blocks[b] = {}
    for iy = 1, ny do blocks[b][iy] = { prof[iy].light.eta_l, prof[iy].heavy.eta_r, prof[iy].all.T_l } end
    -- the bulk pressure: the mean over the bins (equal areas)
    local Pm, Pe, Pp = measure.pressure(g), measure.eos(g, { chi = "henderson" }), measure.eos(g)
    local sm, se, sp = 0, 0, 0
    for k = 1, g.nx * g.ny do
      sm = sm + (Pm.xx[k] + Pm.yy[k]) / 2
      se = se + (Pe.xx[k] + Pe.yy[k]) / 2
      sp = sp + (Pp.xx[k] + Pp.yy[k]) / 2
    end
    P_meas[b], P_eos[b], P_paper[b] = sm / (g.nx * g.ny), se / (g.nx * g.ny), sp / (g.nx * g.ny)
    acc:close()
    sim:close()
  end
  -- Flat profiles: each bin's mean over the replicas within 4 standard
  -- errors of the mean over bins, and chi2 over the bins below 3 per bin.
  -- The replica-to-replica variance is pooled over the bins (the same in
  -- every bin of a uniform gas: 8 x 7 = 56 degrees of freedom, so the
  -- z-scores are nearly normal): a false alarm has odds below 1 in 500.
  for q, what in ipairs { "eta light (left)", "eta heavy (right)", "T all (left)" } do
    local mb, all, ss = {}, {}, 0
    for iy = 1, ny do
      local v = {}
      for b = 1, nblocks do v[b] = blocks[b][iy][q]; all[#all + 1] = v[b] end
      mb[iy] = mean_sd(v)
      for b = 1, nblocks do ss = ss + (v[b] - mb[iy]) ^ 2 end
    end
    local m = mean_sd(all)
    local err = math.sqrt(ss / (nblocks * ny - ny) / nblocks)
    local chi2 = 0
    for iy = 1, ny do
      check(math.abs(mb[iy] - m) < 4 * err + 1e-12, "%s, bin %d: %.5g vs mean %.5g (error %.2g)", what, iy, mb[iy], m, err)
      chi2 = chi2 + ((mb[iy] - m) / err) ^ 2
    end
    check(chi2 < 3 * ny, "%s: chi2 %.1f over %d bins", what, chi2, ny)
  end
  local pm, pm_sd = mean_sd(P_meas)
  local pe = mean_sd(P_eos)
  local pp = mean_sd(P_paper)
  local err = pm_sd / math.sqrt(nblocks)
  check(math.abs(pe - pm) < math.max(4 * err, 0.01 * pm),
        "elastic gas at eta = 0.2: EOS with Henderson %.5g vs measured %.5g (error %.2g)", pe, pm, err)
  check(math.abs(pp - pm) > 0.05 * pm,
        "elastic gas at eta = 0.2: the chi = 1 EOS (%.5g) should miss the measured %.5g", pp, pm)
  -- the equal-mass check of the formula: the EOS is the bulk Z = 1 + 2 eta chi
end

-- ** 3: vertical momentum balance in the vibrated box ******************************
do
  local paper = require "demon.paper"
  local sim = paper.system { N = 300, ratio = 3, seed = 2 }
  sim:run { per_particle = 200 }
  local acc = measure.fields(sim, { nx = 4, ny = 10 })
  local before = sim:totals()
  sim:run { per_particle = 1500, every = 0.5, call = function() acc:sample() end }
  local after = sim:totals()
  local g = acc:grids()
  local P = measure.pressure(g)
  local W, H = sim:box()
  -- integral of P_yy over the box, per unit height: sum P_yy x bin area / L
  local sum = 0
  for k = 1, g.nx * g.ny do sum = sum + P.yy[k] end
  local integral = sum * (W / g.nx) * (H / g.ny) / H
  local dt = after.time - before.time
  local bottom = math.abs(after.wall_impulse.bottom.y - before.wall_impulse.bottom.y) / dt
  local top = math.abs(after.wall_impulse.top.y - before.wall_impulse.top.y) / dt
  check(math.abs(integral - bottom) < 0.02 * bottom,
        "vibrated box: integral of P_yy dx dy / L = %.5g, force on the bottom wall %.5g", integral, bottom)
  -- more precisely (the virial theorem): the centres that meet the walls
  -- are at y = 1/2 and L - 1/2, so the integral is (L - 1)/L of the force
  local exact = (H - 1) / H * (top + bottom) / 2
  check(math.abs(integral - exact) < 0.01 * exact,
        "vibrated box: integral of P_yy = %.5g, (L - 1)/L x mean wall force = %.5g", integral, exact)
  check(math.abs(top - bottom) < 0.02 * bottom, "vibrated box: forces on the top %.5g and bottom %.5g", top, bottom)
  -- and each height carries it: the x-integral of P_yy is the wall force
  local rows = {}
  for iy = 0, g.ny - 1 do
    local s = 0
    for ix = 0, g.nx - 1 do s = s + P.yy[iy * g.nx + ix + 1] end
    rows[#rows + 1] = s * W / g.nx
  end
  for iy = 2, g.ny - 1 do
    check(math.abs(rows[iy] - bottom) < 0.08 * bottom, "vibrated box: P_yy x width at height bin %d: %.4g vs %.4g",
          iy, rows[iy], bottom)
  end
  acc:close()

  -- ** 4: files ****************************************************************
  local dir = os.tmpname()
  os.remove(dir)
  assert(os.execute("mkdir -p " .. dir))
  measure.snapshot(sim, dir .. "/snap.dat", { params = { { "seed", 2 } } })
  local t = columns.read(dir .. "/snap.dat")
  check(#t.rows == 300 and #t.names == 6 and t.params.species_1 == "heavy" and t.params.seed == 2,
        "snapshot: %d rows, %d columns", #t.rows, #t.names)
  local traj = measure.trajectory(dir .. "/traj.xyz")
  traj:frame(sim)
  sim:run { per_particle = 1 }
  traj:frame(sim)
  traj:close()
  local f = assert(io.open(dir .. "/traj.xyz"))
  local lines = {}
  for l in f:lines() do lines[#lines + 1] = l end
  f:close()
  check(#lines == 2 * 302, "xyz: %d lines, expected %d", #lines, 2 * 302)
  check(lines[1] == "300", "xyz: first line %s", lines[1])
  check(lines[2]:match('^Lattice="[%d%.]+ 0 0 0 [%d%.]+ 0 0 0 1" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:masses:R:1:name:S:1 Time=') ~= nil,
        "xyz: comment line %s", lines[2])
  local element, x, y, z, name = lines[3]:match("^(%a+) (%S+) (%S+) (%S+) .* (%a+)$")
  check((element == "H" and name == "heavy" or element == "He" and name == "light") and tonumber(x) and tonumber(y)
        and z == "0", "xyz: atom line %s", lines[3])
  os.execute("rm -rf " .. dir)

  -- mirrored accumulation: force the dense side to the right, then check
  -- that the accumulated density is higher on the left
  sim:close()
  sim = paper.system { N = 200, ratio = 3, seed = 3, y0 = 0 }        -- closed: no flips
  sim:remove { compartment = 1, count = 60 }
  local al = measure.fields(sim, { nx = 2, ny = 1, align = true, h = 0.05 })
  sim:run { per_particle = 20, every = 1, call = function() al:sample() end }
  local gg = al:grids()
  check(gg.all.number[1] > gg.all.number[2], "aligned fields: the dense side is on the left (%g vs %g)",
        gg.all.number[1], gg.all.number[2])
  al:close()
  sim:close()
end

test.done()
