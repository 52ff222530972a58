-- SPDX-License-Identifier: GPL-3.0-or-later
-- columns_cut.lua — a data file cut in its last row is refused, not read
-- short.
--
-- demon ends every row of its data files with a newline, the last one too.
-- A file of demon's (its header names the version) whose text stops
-- before that newline was cut while it was written — a full disk, a killed
-- writer — and its last number may be a shorter one (2789.12345678 read for
-- 2789.1234567890001): columns.read must say so, naming the file, and not
-- hand back a table with a wrong last value. A whole file reads back
-- exactly, and a table from elsewhere (no demon header) keeps being read
-- as it is, with or without a final newline.
local test = require "testlib"
local columns = require "demon.columns"

local path = os.tmpname()
columns.write(path, { title = "cut test", names = { "t", "x" },
                      rows = { { 1, 2789.1234567890001 }, { 2, 3.5 } } })
local whole = test.slurp(path)
test.check(whole:sub(-1) == "\n", "columns.write ends its last row with a newline")

local t = columns.read(path)
test.eq(#t.rows, 2, "the whole file: both rows")
local written = tonumber(whole:match("\n1%s+(%S+)\n"))
test.eq(t.columns.x[1], written, "the whole file: the number as written")

-- Cut at every byte of the last row (but its newline): each is refused.
local last_row_start = #whole - #whole:match("([^\n]*\n)$") + 1
local refused = 0
for cut = last_row_start, #whole - 1 do
  test.spit(path, whole:sub(1, cut))
  local ok, err = pcall(columns.read, path)
  if not ok and err:find("last line is cut", 1, true) and err:find(path, 1, true) then
    refused = refused + 1
  end
end
test.eq(refused, #whole - last_row_start, "a file of demon's cut in its last row: refused, naming the file")

-- Cut in the middle of the number of a row that is not the last: the same.
local mid = whole:find("2789.12", 1, true) + 5
test.spit(path, whole:sub(1, mid))
test.fails_plain("last line is cut", columns.read, path)

-- A table from elsewhere: read as it is, a final newline or not.
test.spit(path, "# t x\n1 2\n3 4")
local other = columns.read(path)
test.eq(#other.rows, 2, "a table from elsewhere without a final newline is read")
test.eq(other.columns.x[2], 4, "its last value")

os.remove(path)
test.done()
