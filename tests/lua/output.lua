-- SPDX-License-Identifier: GPL-3.0-or-later
-- output.lua — demon.output: files are whole at every moment.
--
--  * atomic_write: the file holds exactly the text; overwriting replaces
--    it whole; no temporary file is left; a file that cannot be written
--    is an error naming it, and the old file is untouched.
--  * open_series: the header, then each row on disk as soon as it is
--    written (read back through another handle before the series is
--    closed); numbers in full precision (read back equal); resume keeps
--    the rows, drops those keep() refuses and a row cut short, and never
--    repeats the header.
--  * bad arguments are errors naming the function and the argument.

local output = require "demon.output"
local base = os.tmpname()

local slurp = require("testlib").slurp

local function no_temporaries(path)
  local dir, name = path:match("^(.*)/([^/]*)$")
  local p = io.popen("ls -a '" .. dir .. "'")
  for entry in p:lines() do
    assert(not entry:find(name .. ".tmp", 1, true), "a temporary file was left: " .. entry)
  end
  p:close()
end

-- atomic_write
local final = base .. ".txt"
output.atomic_write(final, "one\ntwo\n")
assert(slurp(final) == "one\ntwo\n")
output.atomic_write(final, "three")
assert(slurp(final) == "three")
no_temporaries(final)
local ok, err = pcall(output.atomic_write, base .. ".no/such/dir/x.txt", "x")
assert(not ok and err:match("demon.output.atomic_write: cannot write .*no/such/dir/x.txt"), tostring(err))
ok, err = pcall(output.atomic_write, final, 3)
assert(not ok and err:match("text: expected a string, got number"), tostring(err))
ok, err = pcall(output.atomic_write, "", "x")
assert(not ok and err:match("expected a file name, got an empty string"), tostring(err))
assert(slurp(final) == "three", "a failed write leaves the old file")

-- open_series: every row on disk at once
local data = base .. ".dat"
local s = output.open_series(data, { "c", "eps" })
assert(slurp(data) == "# c eps\n")
local x = 0.1 + 0.2
s:row(10, x)
assert(slurp(data) == "# c eps\n10 " .. string.format("%.17g", x) .. "\n", "a row is on disk at once")
local back = tonumber(slurp(data):match("\n10 (%S+)\n"))
assert(back == x, "full precision")
s:write("20 free text")
assert(slurp(data):match("20 free text\n$"))
s:row(30, 0.5)
s:close()
ok, err = pcall(s.row, s, 1)
assert(not ok and err:match("closed series"), tostring(err))

-- resume: rows kept, the header once, rows after the checkpoint dropped
local r = output.open_series(data, { "c", "eps" }, { resume = true, keep = function(line)
  return tonumber(line:match("^(%d+)")) <= 20
end })
r:row(25, 1)
r:close()
assert(slurp(data) == "# c eps\n10 " .. string.format("%.17g", x) .. "\n20 free text\n25 1\n", slurp(data))
-- a row cut in the middle of writing it (a kill) is dropped on resume
local f = assert(io.open(data, "ab"))
f:write("26 hal")
f:close()
local cut = output.open_series(data, { "c", "eps" }, { resume = true })
cut:row(26, 2)
cut:close()
assert(slurp(data):match("\n25 1\n26 2\n$"), slurp(data))
local fresh = output.open_series(data, "# new")
fresh:close()
assert(slurp(data) == "# new\n", "without resume the file starts afresh")
no_temporaries(data)

ok, err = pcall(output.open_series, data, 3)
assert(not ok and err:match("header: expected a string or a list"), tostring(err))
ok, err = pcall(output.open_series, data, nil, { resum = true })
assert(not ok and err:match("unknown key 'resum'"), tostring(err))
ok, err = pcall(output.open_series, data, nil, { keep = 1 })
assert(not ok and err:match("opts.keep: expected a function"), tostring(err))

os.remove(final)
os.remove(data)
os.remove(base)
print("output: files whole")
