-- SPDX-License-Identifier: GPL-3.0-or-later
-- cascade.lua — the separation protocol that Barrat & Trizac's conclusion
-- suggests: shake the mixture until one compartment is dense (and rich in
-- heavy grains), keep the grains of that compartment, refill the box to
-- the original N with that composition, and shake again; stage after
-- stage the heavy fraction of the feed rises.  Written on the public API
-- only (demon.new, sim:run, sim:counts, sim:remove, sim:add), as an
-- example of what a script can do.
--
--   demon scenarios/cascade.lua [quick] [key=value ...]
--
-- Its keys, their defaults and meaning, and its cost are declared once,
-- below (demon.args), and listed by `demon scenarios/cascade.lua --help`.
-- Prints and writes (OUT/cascade.dat) one row per stage: N, composition,
-- eps_i* (of that stage's distribution), the heavy fraction in each
-- compartment (dense, dilute; time-averaged), the heavy fraction of the
-- grains kept, the enrichment factor x_kept/x_feed and the separation
-- factor (x_kept/(1 - x_kept)) / (x_feed/(1 - x_feed)).

local paper = require "demon.paper"
local measure = require "demon.measure"
local analysis = require "demon.analysis"

-- The command line, checked before anything runs (demon.args: one line,
-- exit status 2, for a key it does not take or a value of the wrong kind;
-- --help lists them).
local args = require "demon.args"
local o = args.parse(arg, {
  about = "The separation protocol of Barrat & Trizac's conclusion: shake, keep the dense compartment's grains, refill, shake again.",
  modes = { full = "about 2.5 min of one core at the defaults", quick = "3 stages, warm 1000, length 2000: under 15 s" },
  keys = {
    { "N", 1000, "grains at the first stage (and after each refill)", args.whole(2) },
    { "ratio", 3, "the mass ratio m1/m2 (heavy/light)", args.positive },
    { "x", 0.5, "the heavy fraction of the first feed", args.fraction },
    { "stages", { full = 5, quick = 3 }, "the number of stages", args.whole(1) },
    { "keep", "dense", "which compartment's grains are kept: dense (heavy-rich) or dilute (light-rich)",
      args.choice { "dense", "dilute" } },
    { "refill", 1, "1: refill to N with the kept composition; 0: keep only the kept grains (N shrinks, in the same box)", args.whole(0, 1) },
    { "warm", { full = 2000, quick = 1000 }, "collisions per particle to reach the asymmetric state", args.nonnegative },
    { "length", { full = 20000, quick = 2000 }, "collisions per particle measured (sampled every one)", args.positive },
    { "seed", 1, "the seed", args.whole(0) },
    { "out", "out/cascade", "the output folder", args.text },
  },
})
paper.mkdir(o.out)

-- The box is the one of the first stage (the paper's packing 0.015 for N
-- grains); every later stage lives in the same box.
local n1 = math.floor(o.N * o.x + 0.5)
local sim = paper.system { counts = { heavy = n1, light = o.N - n1 }, ratio = o.ratio, seed = o.seed }
local rows = {}
print(string.format("# cascade: N = %d, m1/m2 = %g, keep the %s compartment, %s, %d stages of %d + %d collisions per particle",
                    o.N, o.ratio, o.keep, o.refill == 1 and "refill to N" or "no refill", o.stages, o.warm, o.length))
print("# stage     N  heavy  light  x_feed  eps1*   eps2*  x_dense x_dilute  kept  x_kept  enrich  separ")

for stage = 1, o.stages do
  local c0 = sim:counts()
  local Nh = c0[1].heavy + c0[2].heavy
  local Nl = c0[1].light + c0[2].light
  local N = Nh + Nl
  local x_feed = Nh / N
  sim:run { per_particle = o.warm }
  -- measure: the distribution of eps_i, and the heavy fraction of the dense
  -- and the dilute compartment at every sample
  local rec = measure.series(sim)
  local xd, xl, ns = 0, 0, 0
  sim:run { per_particle = o.length, every = 1, call = function(s)
    rec:sample()
    local c = s:counts()
    local d, l = c[1], c[2]
    if d.total < l.total then d, l = l, d end
    if d.total > 0 and l.total > 0 then
      xd, xl, ns = xd + d.heavy / d.total, xl + l.heavy / l.total, ns + 1
    end
  end }
  local star1 = Nh > 0 and analysis.most_probable(rec:distribution("heavy")) or 0
  local star2 = Nl > 0 and analysis.most_probable(rec:distribution("light")) or 0
  -- keep one compartment's grains, as they are at the end of the stage
  local c = sim:counts()
  local dense = c[1].total >= c[2].total and 1 or 2
  local kept = o.keep == "dense" and dense or 3 - dense
  local kh, kl = c[kept].heavy, c[kept].light
  local x_kept = (kh + kl) > 0 and kh / (kh + kl) or 0
  local odds = function(x) return x / (1 - x) end
  local row = { stage, N, Nh, Nl, x_feed, star1, star2, ns > 0 and xd / ns or 0 / 0, ns > 0 and xl / ns or 0 / 0,
                kh + kl, x_kept, x_kept / x_feed, (x_kept < 1 and x_feed < 1) and odds(x_kept) / odds(x_feed) or 1 / 0 }
  rows[#rows + 1] = row
  print(string.format("%7d %5d %6d %6d %7.4f %6.3f %7.3f %8.4f %8.4f %5d %7.4f %7.4f %6.3f", table.unpack(row)))
  io.stdout:flush()
  if stage == o.stages then break end
  -- the next feed: the kept grains, and (refill) new ones of the same composition
  sim:remove { compartment = 3 - kept }
  if o.refill == 1 then
    local want_h = math.floor(o.N * x_kept + 0.5)
    local add_h, add_l = want_h - kh, (o.N - want_h) - kl
    if add_h > 0 then sim:add { species = "heavy", count = add_h } end
    if add_l > 0 then sim:add { species = "light", count = add_l } end
    if add_h < 0 then sim:remove { species = "heavy", count = -add_h } end
    if add_l < 0 then sim:remove { species = "light", count = -add_l } end
  end
end

local path = o.out .. "/cascade.dat"
paper.write(path, {
  title = "cascade: stages of the Maxwell demon separation protocol (scenarios/cascade.lua)\n" ..
          "x = heavy fraction; x_dense, x_dilute: time-averaged in the more and the less populated compartment; " ..
          "x_kept: of the grains kept at the end of the stage; enrich = x_kept/x_feed; " ..
          "separ = (x_kept/(1-x_kept))/(x_feed/(1-x_feed))",
  params = { { "N", o.N }, { "mass_ratio", o.ratio }, { "x_first", o.x }, { "packing_first", paper.defaults.packing },
             { "alpha", paper.defaults.alpha }, { "y0", paper.defaults.y0 }, { "v0", paper.defaults.v0 },
             { "stages", o.stages }, { "keep", o.keep }, { "refill", o.refill }, { "warm", o.warm },
             { "length", o.length }, { "seed", o.seed } },
  names = { "stage", "N", "N_heavy", "N_light", "x_feed", "eps_heavy_star", "eps_light_star", "x_dense", "x_dilute",
            "kept", "x_kept", "enrich", "separ" },
  rows = rows })
print("# written " .. path)
sim:close()
