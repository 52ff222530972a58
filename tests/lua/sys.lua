-- SPDX-License-Identifier: GPL-3.0-or-later
-- sys.lua — demon.sys: folders, processes and cores without a shell.
--
--  * mkdir makes every folder on the way, again is no error, and through a
--    file fails naming the path and the reason; list gives exactly the
--    names made, sorted byte by byte, without . and ..;
--  * cores is what nproc counts (the same affinity mask);
--  * a spawned process leads its own session and process group (its pid,
--    process group and session in /proc are one number), reads /dev/null,
--    writes both outputs to its log; wait gives its exit status, or 128 +
--    the signal and the signal's name; wait on several returns the first
--    to end, never reaps a child of io.popen, times out with nil, and is
--    stopped by Ctrl-C with "interrupted"; kill reaches the whole group;
--  * mistakes raise, refusals of the system come back as nil and a message
--    naming the file or process and the reason; under --safe all but cores
--    refuse.

local sys = require "demon.sys"
local base = os.tmpname()
os.remove(base)

local test = require "testlib"
local slurp = test.slurp
local expect_error = test.fails

-- A refusal of the system: nil and a message matching the pattern.
local function expect_fail(pattern, ...)
  local v, err = ...
  test.check(v == nil and type(err) == "string" and err:find(pattern), "expected nil and /%s/, got %s, %s",
          pattern, tostring(v), tostring(err))
end

-- ** Folders ****************************************************************

assert(sys.mkdir(base .. "/a/b//c/") == true)
assert(sys.mkdir(base .. "/a/b/c") == true, "mkdir of a folder that is there")
local f = assert(io.open(base .. "/a/file", "w")) f:close()
assert(io.open(base .. "/a/.hidden", "w")):close()
expect_fail("^cannot make the folder " .. base:gsub("%p", "%%%0") .. "/a/file/x: Not a directory$",
            sys.mkdir(base .. "/a/file/x"))
expect_fail("^cannot make the folder .*/a/file: Not a directory$", sys.mkdir(base .. "/a/file"))
expect_error("expected a folder name", sys.mkdir, "")
local names = sys.list(base .. "/a")
assert(table.concat(names, " ") == ".hidden b file", table.concat(names, " "))
for _, n in ipairs { "z", "B", "a10", "a9", "_" } do assert(io.open(base .. "/a/b/c/" .. n, "w")):close() end
assert(table.concat(sys.list(base .. "/a/b/c"), " ") == "B _ a10 a9 z", "byte order")
expect_fail("^cannot list .*/nothing: No such file or directory$", sys.list(base .. "/nothing"))
expect_fail("^cannot list .*/a/file: Not a directory$", sys.list(base .. "/a/file"))

-- ** Cores ******************************************************************

local p = io.popen("nproc")
local nproc = math.tointeger(p:read("n"))
p:close()
assert(sys.cores() == nproc, "cores " .. sys.cores() .. ", nproc " .. tostring(nproc))

-- ** Processes **************************************************************

local log = base .. "/log"
local pid = assert(sys.spawn({ "sh", "-c", "echo out; echo err >&2; cat; exit 3" }, { log = log }))
local got, code, signal = sys.wait(pid)
assert(got == pid and code == 3 and signal == nil, "exit status: " .. tostring(code))
assert(slurp(log) == "out\nerr\n", "the log: " .. slurp(log))   -- cat read /dev/null: nothing

-- its own session and process group: pid, pgrp and session are one number
pid = assert(sys.spawn({ "cut", "-d", " ", "-f", "1,5,6", "/proc/self/stat" }, { log = log }))
assert(select(2, sys.wait(pid)) == 0)
assert(slurp(log) == string.format("%d %d %d\n", pid, pid, pid), "pid pgrp session: " .. slurp(log))

-- the first of several to end; a timeout; a signal's death; a group kill
local slow = assert(sys.spawn({ "sh", "-c", "sleep 30 & echo $! ; wait" }, { log = log }))
local quick = assert(sys.spawn { "true" })
assert(sys.wait({ slow, quick }) == quick, "the quick one ends first")
assert(select("#", sys.wait(slow, 0.05)) == 1 and sys.wait(slow, 0) == nil, "a timeout gives nil")
local sleeper
for _ = 1, 200 do
  sleeper = math.tointeger(tonumber(slurp(log):match("%d+")))
  if sleeper then break end
  sys.wait(slow, 0.01)
end
assert(sleeper, "the group's second process")
assert(sys.kill(slow) == true)
got, code, signal = sys.wait({ slow })
assert(got == slow and code == 128 + 15 and signal == "SIGTERM", tostring(code) .. " " .. tostring(signal))
local gone
for _ = 1, 200 do   -- the sleep, reaped by init once the TERM reached it
  gone = sys.kill(sleeper, "CONT") == nil
  if gone then break end
  io.open("/dev/null"):close()
  os.execute("sleep 0.01")
end
assert(gone, "kill reached the whole group")
expect_fail("^cannot signal process " .. slow .. ": No such process$", sys.kill(slow))

-- a child of io.popen is not reaped by wait
local popen = io.popen("sleep 0.2; echo popen")
quick = assert(sys.spawn { "true" })
assert(sys.wait({ quick }) == quick)
assert(popen:read("l") == "popen")
local ok, how, status = popen:close()
assert(ok == true and how == "exit" and status == 0, "io.popen lost its child: " .. tostring(how))
expect_fail("^cannot wait for process 1: No child processes$", sys.wait(1))

-- Ctrl-C while waiting: "interrupted", and the child is still ours
local me = math.tointeger(io.open("/proc/self/stat"):read("n"))
slow = assert(sys.spawn { "sleep", "30" })
local killer = assert(sys.spawn { "sh", "-c", "sleep 0.2; kill -INT " .. me })
ok, got = pcall(sys.wait, slow)
assert(not ok and got:find("interrupted"), "Ctrl-C: " .. tostring(got))
assert(sys.wait(killer) == killer)
assert(sys.kill(slow, "KILL") and select(3, sys.wait(slow)) == "SIGKILL")

-- dir: the program runs in that folder; the log is named from here
local pwd_log = base .. "/pwd.log"
local pwd = assert(sys.spawn({ "pwd" }, { log = pwd_log, dir = base .. "/a/b" }))
assert(select(2, sys.wait(pwd)) == 0)
assert(slurp(pwd_log) == base .. "/a/b\n", "spawn in dir: " .. slurp(pwd_log))
expect_fail("^cannot run in the folder " .. base:gsub("%p", "%%%0") .. "/none: No such file or directory$",
            sys.spawn({ "true" }, { dir = base .. "/none" }))
expect_error("dir: expected a folder name", sys.spawn, { "true" }, { dir = "" })

-- isatty: a file or a pipe is no terminal; a closed file is a mistake
local plain <close> = assert(io.open(base .. "/a/file", "r"))
assert(sys.isatty(plain) == false, "a file is not a terminal")
local pipe = io.popen("true")
assert(sys.isatty(pipe) == false, "a pipe is not a terminal")
pipe:close()
expect_error("expected an open file", sys.isatty, pipe)
expect_error("demon.sys.isatty: file: expected a Lua file %(io.stdout, io.stderr, ...%), got string 'stderr'", sys.isatty, "stderr")
local tty = io.open("/dev/tty", "r")       -- only where there is a terminal
if tty then assert(sys.isatty(tty) == true, "/dev/tty is a terminal") tty:close() end

-- clock: monotonic, in seconds (a sleep of 0.2 s takes at least 0.2 s of it)
local t0 = sys.clock()
local nap = assert(sys.spawn { "sleep", "0.2" })
assert(sys.wait(nap) == nap)
local t1 = sys.clock()
assert(t1 - t0 >= 0.2 and t1 - t0 < 30, "clock: sleep 0.2 took " .. (t1 - t0) .. " s")
assert(sys.clock() >= t1, "clock: never goes back")

-- refusals and mistakes
expect_fail("^cannot run /no/such/program: No such file or directory$", sys.spawn { "/no/such/program" })
expect_fail("^cannot write /no/such/dir/log: No such file or directory$",
            sys.spawn({ "true" }, { log = "/no/such/dir/log" }))
expect_error("empty list", sys.spawn, {})
expect_error("demon.sys.spawn: argv%[2%]: expected a string, got table", sys.spawn, { "true", {} })
expect_error("unknown option 'logs' %(the options are log, dir%)", sys.spawn, { "true" }, { logs = "x" })
expect_error("unknown signal 'NOPE'", sys.kill, 12345, "NOPE")
expect_error("expected a process id", sys.kill, 0)
expect_error("demon.sys.wait: pids%[2%]: expected a process id %(> 0%), got string 'x'", sys.wait, { 1, "x" })

-- under --safe
local demon_cmd = "'" .. demon.executable .. "' --safe -e "
for _, fn in ipairs { "mkdir([[x]])", "list([[.]])", "spawn{[[true]]}", "wait(1)", "kill(1)" } do
  local pp = io.popen(demon_cmd .. "'require(\"demon.sys\")." .. fn .. "' 2>&1")
  local out = pp:read("a")
  pp:close()
  assert(out:find("demon.sys.%a+: not allowed under demon %-%-safe"), fn .. ": " .. out)
end
local pp = io.popen(demon_cmd .. "'print(require(\"demon.sys\").cores())'")
assert(math.tointeger(pp:read("n")) == nproc, "cores under --safe")
pp:close()

os.execute("rm -rf '" .. base .. "'")
test.done()
