-- SPDX-License-Identifier: GPL-3.0-or-later
-- prelude.lua — the parts of the demon module written in Lua.
--
-- Not a module of its own: luaopen_demon runs this file with the module
-- table and the method table of demon.sim, so what it adds there is part
-- of `demon` exactly like the C functions.

local _, methods = ...        -- the module table, the sim methods

-- Granular temperature by compartment and species, in the shape of
-- sim:counts(): { { total = T, heavy = T1, light = T2 }, ... }.
-- A species absent from a compartment has T = 0 there.
function methods:temperatures()
  local species = self:species()
  local result = {}
  for c = 1, #self:counts() do
    local row = { total = (self:temperature { compartment = c }) }
    for _, sp in ipairs(species) do
      row[sp.name] = (self:temperature { species = sp.name, compartment = c })
    end
    result[c] = row
  end
  return result
end
