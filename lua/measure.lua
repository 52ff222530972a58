-- SPDX-License-Identifier: GPL-3.0-or-later
-- measure.lua — what the paper measures on a running simulation: time
-- series of the asymmetry, coarse-grained fields averaged with the dense
-- compartment kept on one side, the x-averaged profiles of each
-- compartment, the pressure tensor from the paper's equation of state and
-- measured directly, its divergence, and snapshots (columns and extended
-- XYZ for OVITO).
--
--   local measure = require "demon.measure"
--   local rec = measure.series(sim, { path = "series.dat", params = {...} })
--   local acc = measure.fields(sim, { nx = 20, ny = 20, align = true, h = 0.05 })
--   sim:run{ per_particle = 1e4, every = 1, call = function() rec:sample(); acc:sample() end }
--   rec:close()
--   local g = acc:grids()                     --> g.all, g.heavy, g.light (f:grid tables)
--   local prof = measure.profiles(g)           --> per height: eta, T, Tx, Ty left and right
--   local P = measure.eos(g, { chi = "henderson" })   --> P.xx, P.yy per bin
--
-- The statistics of the numbers (order parameters, flips) are in
-- demon.analysis; files are written by demon.columns.

local columns = require "demon.columns"
local analysis = require "demon.analysis"

local M = {}

local function species_names(sim)
  local names = {}
  for i, sp in ipairs(sim:species()) do names[i] = sp.name end
  return names
end

-- ** Time series of the asymmetry ***********************************************

local series = {}
series.__index = series

-- A recorder of eps and each eps_i.  opts: path (stream rows to this file;
-- none: memory only), title, params (header), keep (default true: keep the
-- values in memory as rec.t, rec.cpp, rec.eps, rec.by[name], rec.left,
-- rec.left_by[name]).  Columns: per_particle, time, N_left, N_left_NAME...,
-- eps, eps_NAME...
function M.series(sim, opts)
  opts = opts or {}
  local names = species_names(sim)
  local rec = setmetatable({ sim = sim, names = names, keep = opts.keep ~= false,
                             t = {}, cpp = {}, eps = {}, left = {}, by = {}, left_by = {} }, series)
  for _, n in ipairs(names) do rec.by[n], rec.left_by[n] = {}, {} end
  if opts.path then
    local cols = { "per_particle", "time", "N_left" }
    for _, n in ipairs(names) do cols[#cols + 1] = "N_left_" .. n end
    cols[#cols + 1] = "eps"
    for _, n in ipairs(names) do cols[#cols + 1] = "eps_" .. n end
    local formats = { "%.6g", "%.10g" }
    for i = 3, #cols do formats[i] = i <= 3 + #names and "%d" or "%.6f" end
    rec.writer = columns.open(opts.path, {
      title = opts.title or "demon: time series of the asymmetry eps = (N - 2 N_left)/(2N)",
      params = opts.params, names = cols, formats = formats })
  end
  return rec
end

-- Record the present state; returns eps and the table of eps_i.
function series:sample()
  local s = self.sim
  local c = s:counts()[1]
  local eps, by = s:asymmetry()
  local cpp, t = s:per_particle(), s:time()
  if self.keep then
    local k = #self.t + 1
    self.t[k], self.cpp[k], self.eps[k], self.left[k] = t, cpp, eps, c.total
    for _, n in ipairs(self.names) do
      self.by[n][k] = by[n]
      self.left_by[n][k] = c[n]
    end
  end
  if self.writer then
    local row = { cpp, t, c.total }
    for _, n in ipairs(self.names) do row[#row + 1] = c[n] end
    row[#row + 1] = eps
    for _, n in ipairs(self.names) do row[#row + 1] = by[n] end
    self.writer:row(row)
  end
  return eps, by
end

function series:close() if self.writer then self.writer:close() end end

-- The distribution of eps (species nil) or eps_i over the samples, on the
-- lattice of its population.
function series:distribution(species)
  local s = self.sim
  local N, left = s:count(), self.left
  if species then
    for _, sp in ipairs(s:species()) do if sp.name == species then N = sp.count end end
    left = self.left_by[species]
  end
  local w = {}
  for n = 1, N + 1 do w[n] = 0 end
  for _, n in ipairs(left) do w[n + 1] = w[n + 1] + 1 end
  return analysis.lattice(w, N)
end

-- ** Fields with the dense side on the left ***********************************

local fields = {}
fields.__index = fields

-- An accumulator of coarse-grained fields (sim:fields) that can keep the
-- dense compartment on the left: with align = true, each sample and the
-- collisions after it are mirrored (x -> S - x) while the right side is
-- the dense one.  Which side is dense is decided with hysteresis, as for
-- flips: it changes only when eps crosses -h or +h (h default 0: the sign
-- of eps).  opts: nx, ny (default 20 x 20; nx even, so that the separator
-- at S/2 is a bin edge), align, h.
function M.fields(sim, opts)
  opts = opts or {}
  local acc = setmetatable({ sim = sim, align = opts.align or false, h = opts.h or 0,
                             mirrored = false, names = species_names(sim), samples = 0,
                             flips = 0 }, fields)
  acc.f = sim:fields { nx = opts.nx or 20, ny = opts.ny or 20 }
  if acc.align then
    acc.mirrored = sim:asymmetry() > 0
    acc:_orient()
  end
  return acc
end

-- Dense on the right means N_left < N/2, that is eps > 0.  acc.flips
-- counts the changes of side (flips, with hysteresis h) seen so far.
function fields:_orient()
  local eps = self.sim:asymmetry()
  local m = self.mirrored
  if eps > self.h then m = true elseif eps < -self.h then m = false end
  if m ~= self.mirrored then self.flips = self.flips + 1 end
  self.mirrored = m
  self.f:mirror(m)
end

-- Add one snapshot (and decide the orientation of what follows).
function fields:sample()
  if self.align then self:_orient() end
  self.f:sample { mirror = self.mirrored }
  self.samples = self.samples + 1
end

function fields:reset()
  self.f:reset()
  self.samples = 0
end

function fields:close() self.f:close() end

-- Every bin, for all particles and for each species: { all = grid,
-- NAME = grid, ... } (the tables of f:grid), plus nx, ny, width, height.
function fields:grids()
  local g = { all = self.f:grid(), nx = 0, ny = 0 }
  for _, n in ipairs(self.names) do g[n] = self.f:grid { species = n } end
  g.nx, g.ny = g.all.nx, g.all.ny
  g.width, g.height = self.sim:box()
  g.species = self.sim:species()
  g.restitution = self.sim:restitution()
  return g
end

-- ** Profiles of each compartment ************************************************

-- The x-averages of the paper (section IV) in each half of the box:
-- eta_i^l(y) = (2/S) int_0^{S/2} eta_i dx and eta_i^r(y) over S/2..S, and
-- the temperatures of the same strips (number-weighted: the T of all the
-- particles of species i seen in the strip).  Returns a list of rows, one
-- per height bin, with fields y (bin centre, fraction of L) and, for each
-- species NAME and for "all": eta_l, eta_r, T_l, T_r, Tx_l, Tx_r, Ty_l, Ty_r
-- as row[NAME].eta_l etc.
function M.profiles(g)
  local nx, ny = g.nx, g.ny
  assert(nx % 2 == 0, "demon.measure.profiles: nx must be even (the separator is at S/2)")
  local half = nx // 2
  local rows = {}
  local sets = { "all" }
  for _, sp in ipairs(g.species) do sets[#sets + 1] = sp.name end
  for iy = 0, ny - 1 do
    local row = { y = (iy + 0.5) / ny }
    for _, name in ipairs(sets) do
      local G = g[name]
      local r = {}
      for side, range in pairs { l = { 0, half - 1 }, r = { half, nx - 1 } } do
        local eta, n, tx, ty = 0, 0, 0, 0
        for ix = range[1], range[2] do
          local k = iy * nx + ix + 1
          eta = eta + G.packing[k]
          n = n + G.number[k]
          tx = tx + G.number[k] * G.Tx[k]
          ty = ty + G.number[k] * G.Ty[k]
        end
        r["eta_" .. side] = eta / half
        r["Tx_" .. side] = n > 0 and tx / n or 0
        r["Ty_" .. side] = n > 0 and ty / n or 0
        r["T_" .. side] = (r["Tx_" .. side] + r["Ty_" .. side]) / 2
        r["n_" .. side] = n
      end
      row[name] = r
    end
    rows[#rows + 1] = row
  end
  return rows
end

-- ** The pressure tensor ***************************************************************

-- Contact values of the pair distribution for disks.  "one": chi = 1, as
-- in the paper; "henderson": Henderson's (1 - 7 eta/16)/(1 - eta)^2 for
-- equal disks, extended to mixtures in the usual way
-- chi_ij = 1/(1 - eta) + (9/16) eta/(1 - eta)^2 (sigma_i sigma_j / sigma_ij) <sigma>/<sigma^2>;
-- or a function(eta, i, j, x) of your own.
function M.contact(kind)
  if kind == nil or kind == "one" then return function() return 1 end end
  if type(kind) == "function" then return kind end
  if kind == "henderson" then
    return function(eta, si, sj, m1, m2)
      local sij = (si + sj) / 2
      return 1 / (1 - eta) + (9 / 16) * eta / (1 - eta) ^ 2 * (si * sj / sij) * (m1 / m2)
    end
  end
  error("demon.measure.contact: expected 'one', 'henderson' or a function, got " .. tostring(kind), 2)
end

-- The paper's equation of state (eq. eos, d = 2) in every bin:
--   P_aa = sum_i rho_i T_ia + rho eta 2 sum_ij x_i x_j m_j/(m_i + m_j) (1 + alpha_ij)
--          T_ia (sigma_ij^2/<sigma^2>) chi_ij,
-- with T_ia = <m v_a^2> of species i in the bin, rho_i its number density,
-- eta the local packing fraction.  opts.chi: "one" (default, the paper),
-- "henderson" or a function (see M.contact).  Returns { xx = {...},
-- yy = {...}, ideal_xx, ideal_yy }, lists in the bins' order.
function M.eos(g, opts)
  opts = opts or {}
  local chi = M.contact(opts.chi)
  local sp, alpha = g.species, g.restitution
  local area = (g.width / g.nx) * (g.height / g.ny)
  local out = { xx = {}, yy = {}, ideal_xx = {}, ideal_yy = {} }
  for k = 1, g.nx * g.ny do
    local rho, eta, m1, m2 = 0, g.all.packing[k], 0, 0
    local r = {}
    for i, s in ipairs(sp) do
      r[i] = g[s.name].number[k] / area
      rho = rho + r[i]
    end
    for i, s in ipairs(sp) do
      local x = rho > 0 and r[i] / rho or 0
      m1 = m1 + x * s.diameter
      m2 = m2 + x * s.diameter ^ 2
    end
    local res = {}
    for _, a in ipairs { "x", "y" } do
      local ideal, coll = 0, 0
      for i, si in ipairs(sp) do
        local Ti = g[si.name]["T" .. a][k]
        ideal = ideal + r[i] * Ti
        for j, sj in ipairs(sp) do
          if rho > 0 then
            local sij = (si.diameter + sj.diameter) / 2
            coll = coll + (r[i] / rho) * (r[j] / rho) * sj.mass / (si.mass + sj.mass) *
                   (1 + alpha[i][j]) * Ti * sij ^ 2 / m2 * chi(eta, si.diameter, sj.diameter, m1, m2)
          end
        end
      end
      res[a] = { ideal, ideal + rho * eta * 2 * coll }
    end
    out.ideal_xx[k], out.xx[k] = res.x[1], res.x[2]
    out.ideal_yy[k], out.yy[k] = res.y[1], res.y[2]
  end
  return out
end

-- The pressure tensor measured in every bin: the kinetic part of the
-- snapshots plus the collisional transfer along the lines of centres.
-- Returns { xx, yy, xy, kin_xx, kin_yy, coll_xx, coll_yy }.
function M.pressure(g)
  local a = g.all
  local out = { xx = {}, yy = {}, xy = {}, kin_xx = a.Pkin_xx, kin_yy = a.Pkin_yy,
                coll_xx = a.Pcoll_xx, coll_yy = a.Pcoll_yy }
  for k = 1, g.nx * g.ny do
    out.xx[k] = a.Pkin_xx[k] + a.Pcoll_xx[k]
    out.yy[k] = a.Pkin_yy[k] + a.Pcoll_yy[k]
    out.xy[k] = a.Pkin_xy[k] + a.Pcoll_xy[k]
  end
  return out
end

-- Derivatives on the grid (central differences, one-sided at the edges
-- and beside a wall).  opts.wall = { x = 0.5, from = 0.4, to = 1 } (the
-- separator, fractions of the box): no difference is taken across it.
-- Returns d/dx and d/dy of the field f (a list in the bins' order).
function M.gradient(g, f, opts)
  local nx, ny = g.nx, g.ny
  local dx, dy = g.width / nx, g.height / ny
  local wall = opts and opts.wall
  local function blocked(ix1, ix2, iy)            -- is the wall between columns ix1 < ix2?
    if not wall then return false end
    local xb = ix2 / nx
    local y = (iy + 0.5) / ny
    return math.abs(xb - wall.x) < 0.5 / nx and y >= wall.from and y <= (wall.to or 1)
  end
  local gx, gy = {}, {}
  local function at(ix, iy) return f[iy * nx + ix + 1] end
  for iy = 0, ny - 1 do
    for ix = 0, nx - 1 do
      local k = iy * nx + ix + 1
      local left = ix > 0 and not blocked(ix - 1, ix, iy)
      local right = ix < nx - 1 and not blocked(ix, ix + 1, iy)
      if left and right then gx[k] = (at(ix + 1, iy) - at(ix - 1, iy)) / (2 * dx)
      elseif right then gx[k] = (at(ix + 1, iy) - at(ix, iy)) / dx
      elseif left then gx[k] = (at(ix, iy) - at(ix - 1, iy)) / dx
      else gx[k] = 0 end
      if iy > 0 and iy < ny - 1 then gy[k] = (at(ix, iy + 1) - at(ix, iy - 1)) / (2 * dy)
      elseif iy < ny - 1 then gy[k] = (at(ix, iy + 1) - at(ix, iy)) / dy
      elseif iy > 0 then gy[k] = (at(ix, iy) - at(ix, iy - 1)) / dy
      else gy[k] = 0 end
    end
  end
  return gx, gy
end

-- The divergence of a pressure tensor P = { xx, yy, xy (optional) }:
-- { x = dPxx/dx + dPxy/dy, y = dPxy/dx + dPyy/dy (the two components of
-- div P, both 0 in a fluid at rest), paper = dPxx/dx + dPyy/dy (the
-- combination the paper checks), and the four derivatives }.
function M.divergence(g, P, opts)
  local xx_x = M.gradient(g, P.xx, opts)
  local _, yy_y = M.gradient(g, P.yy, opts)
  local xy_x, xy_y
  if P.xy then xy_x, xy_y = M.gradient(g, P.xy, opts) end
  local out = { x = {}, y = {}, paper = {}, dxx_dx = xx_x, dyy_dy = yy_y }
  for k = 1, g.nx * g.ny do
    out.paper[k] = xx_x[k] + yy_y[k]
    out.x[k] = xx_x[k] + (xy_y and xy_y[k] or 0)
    out.y[k] = yy_y[k] + (xy_x and xy_x[k] or 0)
  end
  return out
end

-- Write per-bin fields as a gnuplot-ready table (blocks of constant y
-- separated by blank lines, for `splot ... with pm3d` or `plot ... with
-- image`): columns x, y (bin centres, fractions of the box) and each named
-- list of fields = { { "name", list }, ... }.
function M.write_grid(path, g, fields_list, header)
  local names = { "x", "y" }
  for _, f in ipairs(fields_list) do names[#names + 1] = f[1] end
  local w = columns.open(path, { title = header and header.title or "demon: coarse-grained fields",
                                 params = header and header.params, names = names })
  for iy = 0, g.ny - 1 do
    for ix = 0, g.nx - 1 do
      local k = iy * g.nx + ix + 1
      local row = { (ix + 0.5) / g.nx, (iy + 0.5) / g.ny }
      for _, f in ipairs(fields_list) do row[#row + 1] = f[2][k] end
      w:row(row)
    end
    w:blank()
  end
  w:close()
end

-- ** Snapshots *************************************************************************

-- Positions, velocities and species of every particle as columns:
-- x, y, vx, vy, species (number, in species order), compartment.
function M.snapshot(sim, path, header)
  local p = sim:particles()
  local index = {}
  local params = {}
  for i, sp in ipairs(sim:species()) do
    index[sp.name] = i
    params[#params + 1] = { "species_" .. i, sp.name }
  end
  local W, H = sim:box()
  for _, kv in ipairs { { "width", W }, { "height", H }, { "time", sim:time() },
                        { "per_particle", sim:per_particle() } } do params[#params + 1] = kv end
  for _, kv in ipairs(header and header.params or {}) do params[#params + 1] = kv end
  local w = columns.open(path, { title = header and header.title or "demon: snapshot",
                                 params = params,
                                 names = { "x", "y", "vx", "vy", "species", "compartment" } })
  for i = 1, #p.x do
    w:row { p.x[i], p.y[i], p.vx[i], p.vy[i], index[p.species[i]], p.compartment[i] }
  end
  w:close()
end

local trajectory = {}
trajectory.__index = trajectory

-- An extended-XYZ trajectory (OVITO, ASE): traj:frame(sim) appends one
-- frame, traj:close() finishes the file (demon.atomic: a temporary file
-- beside PATH until then, so a trajectory that exists is whole).
-- Each frame: N, then Lattice="S 0 0 0 L 0 0 0 1"
-- Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:masses:R:1:name:S:1
-- Time=t pbc="F F F", then one line per particle (z = 0).  The species
-- column must hold chemical symbols (ASE refuses any other word), so it
-- gives species k the element of atomic number k (H, He, Li, ...); the
-- species' own name is the column name.  velo and radius are the names
-- OVITO maps to velocities and radii, masses the one ASE maps to masses.
local element = { "H", "He", "Li", "Be", "B", "C", "N", "O", "F", "Ne", "Na", "Mg", "Al", "Si",
                  "P", "S", "Cl", "Ar", "K", "Ca", "Sc", "Ti", "V", "Cr", "Mn", "Fe", "Co", "Ni",
                  "Cu", "Zn", "Ga", "Ge", "As", "Se", "Br", "Kr" }

function M.trajectory(path)
  local f, err = require("demon.atomic").open(path)
  if not f then error("demon.measure.trajectory: " .. err, 2) end
  return setmetatable({ f = f, path = path, frames = 0 }, trajectory)
end

-- Per species name: its stand-in element, radius and mass.
local function species_columns(sim)
  local by = {}
  for k, sp in ipairs(sim:species()) do
    by[sp.name] = { element = element[k] or "X", radius = sp.diameter / 2, mass = sp.mass }
  end
  return by
end

local function written(ok, err)
  if not ok then error("demon.measure.trajectory: " .. err, 3) end
end

function trajectory:frame(sim)
  local p = sim:particles()
  local W, H = sim:box()
  local by = species_columns(sim)
  local walls = sim:walls()
  local pbc = string.format('pbc="%s %s F"', walls.left == "periodic" and "T" or "F",
                            walls.bottom == "periodic" and "T" or "F")
  local f = self.f
  written(f:write(#p.x, "\n"))
  written(f:write(string.format('Lattice="%.10g 0 0 0 %.10g 0 0 0 1" ' ..
                        'Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:masses:R:1:name:S:1 Time=%.10g %s\n',
                        W, H, sim:time(), pbc)))
  for i = 1, #p.x do
    local sp = by[p.species[i]]
    written(f:write(string.format("%s %.10g %.10g 0 %.10g %.10g 0 %.10g %.10g %s\n", sp.element, p.x[i],
                                  p.y[i], p.vx[i], p.vy[i], sp.radius, sp.mass, p.species[i])))
  end
  self.frames = self.frames + 1
end

function trajectory:close()
  if not self.f then return end
  local f = self.f
  self.f = nil
  written(f:close())
end

-- One frame as its own file.
function M.xyz(sim, path)
  local t = M.trajectory(path)
  t:frame(sim)
  t:close()
end

return M
