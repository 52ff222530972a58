# SPDX-License-Identifier: GPL-3.0-or-later
# ecosystem.sh — every kind of table demon writes loads in numpy (Debian's
# python3-numpy) with its column names from the header, as docs/data.md
# says, and in gnuplot; the extended-XYZ files load in ASE (python3-ase)
# with species, masses, radii and velocities.  Each is checked against what
# the script that wrote it printed (to the digits the file keeps), or, for
# watch --record, against an exact identity: 2 N eps = N - 2 N_left is a
# whole number.
# The kinds: a measure.series file, a measure.snapshot, a columns.write
# table (the scenarios' .dat), a sweep's run records (DIR/KEY=V_seed=S.dat),
# `demon merge`'s table (one block per run), `demon watch --record`, and
# measure.xyz / measure.trajectory.
# Usage: bash ecosystem.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# Debian's python3 (the one with python3-numpy and python3-ase), else the PATH's.
python=
for p in /usr/bin/python3 python3; do
  if "$p" -c 'import numpy, ase' 2>/dev/null; then python=$p; break; fi
done
if [ -z "$python" ]; then
  echo "FAIL: no python3 with numpy and ase (Debian: apt-get install python3-numpy python3-ase)"
  exit 1
fi

# One script writes each library kind and prints, one line each, what it wrote.
cat >write.lua <<'LUA'
local measure, columns = require "demon.measure", require "demon.columns"
local sim = demon.new { species = { { name = "heavy", mass = 3, count = 30 }, { name = "light", count = 31 } },
  packing = 0.05, restitution = 0.9, walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },
  separators = { { x = 0.5, from = 0.4, to = 1.0 } }, seed = 7 }
local rec = measure.series(sim, { path = "series.dat", params = { { "N", 61 } } })
sim:run { per_particle = 40, every = 5, call = function(s)
  local eps, by = rec:sample()
  print(string.format("series %.17g %.17g %.17g", s:time(), eps, by.light))
end }
rec:close()
measure.snapshot(sim, "snap.dat")
local traj = measure.trajectory("traj.xyz")
traj:frame(sim)
local species = {}
for k, sp in ipairs(sim:species()) do species[sp.name] = k end
local function print_particles(tag)
  local p = sim:particles()
  for i = 1, #p.x do
    print(string.format("%s %d %.17g %.17g %.17g %.17g %s %d", tag, i, p.x[i], p.y[i], p.vx[i], p.vy[i],
                        p.species[i], species[p.species[i]]))
  end
end
print_particles("frame0")
sim:run { per_particle = 2 }
traj:frame(sim)
traj:close()
print_particles("frame1")
measure.xyz(sim, "one.xyz")
print(string.format("box %.17g %.17g time %.17g", sim:box(), select(2, sim:box()), sim:time()))
local rows = {}
for k = 1, 5 do rows[k] = { k, k / 3, sim:energy() * k } ; print(string.format("table %d %.17g %.17g", k, k / 3, sim:energy() * k)) end
columns.write("table.dat", { title = "a table", params = { { "seed", 7 } }, names = { "k", "third", "energy_k" }, rows = rows })
LUA
"$demon" write.lua >printed 2>err && ok || { fail "write.lua: $(cat err)"; finish; exit 1; }

# A sweep (its run records) and its merge, the worker printing what it writes.
cat >work.lua <<'LUA'
local columns = require "demon.columns"
local P = demon.params
local sim = demon.new { species = { { name = "a", count = P.N } }, packing = 0.05, seed = P.seed,
                        walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } } }
local st = sim:run { per_particle = 20 }
print(string.format("run %d %d %.17g %d", P.N, P.seed, sim:temperature(), st.collisions))
columns.write(P.out, { title = "one run", params = { { "N", P.N } }, names = { "k", "T", "collisions" },
                       rows = { { 1, sim:temperature(), st.collisions } } })
LUA
"$demon" sweep work.lua --grid N=20,30 --seeds 2 --out S --quiet >sweep.log 2>&1 && ok || fail "sweep: $(cat sweep.log)"
cat S/logs/*.log | grep '^run ' >>printed
"$demon" merge S >merged.dat && ok || fail "demon merge"

# demon watch --record, in a pseudo-terminal of script(1).
TERM=xterm script -qec "$(printf '%q ' "$demon" watch --frames 12 --record record.dat "$src/scenarios/classroom.lua")" \
  /dev/null </dev/null >/dev/null 2>&1
[ -s record.dat ] && ok || fail "demon watch --record wrote nothing"

# gnuplot reads every table: as many points as numpy finds rows; index K of
# the merge is run K.
for f in series.dat snap.dat table.dat "S/N=30_seed=2.dat" merged.dat record.dat; do
  gnuplot -e "set table '$tmp/gp.txt'; plot '$f' using 1:2 with points" 2>gp.err
  grep -cvE '^(#|[[:space:]]*$)' gp.txt | sed "s|^|$f |" >>gnuplot.counts
  grep -v '^Warning: empty [xy] range' gp.err | grep -q . && fail "gnuplot on $f: $(cat gp.err)"   # one point: a range of 0
done
gnuplot -e "set table '$tmp/gp.txt'; plot 'merged.dat' index 1 using 4:5 with points" 2>gp.err
grep -vE '^(#|[[:space:]]*$)' gp.txt | awk '{ print "index1", $1, $2 }' >>gnuplot.counts

"$python" - >python.out 2>&1 <<'PY'
import numpy as np
from ase.io import read

failed = 0
def check(ok, what):
    global failed
    print(("ok: " if ok else "FAIL: ") + what)
    failed += not ok

# docs/data.md's reader: the names are the last header line before the rows.
def names_of(path):
    names = None
    with open(path) as f:
        for line in f:
            if not line.startswith("#"):
                break
            names = line[1:].split()
    return names
def load(path):
    return np.loadtxt(path, dtype=[(name, float) for name in names_of(path)])

printed = {}
for line in open("printed"):
    w = line.split()
    printed.setdefault(w[0], []).append(w[1:])

# Each value written with 10 significant digits (%.10g) is within half a
# unit of the 10th digit of the printed one; %.6f within 5e-7.
def close(a, b, rel=5e-10, abs_=0.0):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= rel * np.abs(b) + abs_ + 1e-300))

s = load("series.dat")
p = np.array(printed["series"], float)
check(s.dtype.names == ("per_particle", "time", "N_left", "N_left_heavy", "N_left_light", "eps", "eps_heavy", "eps_light"),
      "series.dat: names %s" % (s.dtype.names,))
check(close(s["time"], p[:, 0]), "series.dat: the time column is what the script printed")
check(close(s["eps"], p[:, 1], 0, 5e-7) and close(s["eps_light"], p[:, 2], 0, 5e-7), "series.dat: eps, eps_light as printed")
check(np.array_equal(s["eps"] * 2 * 61, 61 - 2 * s["N_left"]) or close(s["eps"] * 122, 61 - 2 * s["N_left"], 0, 122 * 5e-7),
      "series.dat: 2 N eps = N - 2 N_left")
check(np.loadtxt("series.dat").shape == (len(p), 8), "series.dat: numpy.loadtxt reads it whole")

f0 = np.array([r[1:5] for r in printed["frame0"]], float)
sp0 = np.array([int(r[6]) for r in printed["frame0"]])
snap = load("snap.dat")
check(snap.dtype.names == ("x", "y", "vx", "vy", "species", "compartment"), "snap.dat: names %s" % (snap.dtype.names,))
check(close(np.column_stack([snap["x"], snap["y"], snap["vx"], snap["vy"]]), f0), "snap.dat: x y vx vy as printed")
check(np.array_equal(snap["species"], sp0), "snap.dat: the species numbers")

t = load("table.dat")
pt = np.array(printed["table"], float)
check(np.array_equal(t["k"], pt[:, 0]) and close(t["third"], pt[:, 1]) and close(t["energy_k"], pt[:, 2]),
      "table.dat (columns.write): every column as printed")

runs = {(int(r[0]), int(r[1])): (float(r[2]), int(r[3])) for r in printed["run"]}
check(len(runs) == 4, "four runs printed")
for (N, seed), (T, coll) in runs.items():
    r = load("S/N=%d_seed=%d.dat" % (N, seed))
    check(r.dtype.names == ("k", "T", "collisions") and close(r["T"], T) and r["collisions"] == coll,
          "run record N=%d seed=%d: T and collisions as printed" % (N, seed))
m = load("merged.dat")
g = np.genfromtxt("merged.dat", names=names_of("merged.dat"), dtype=None, encoding=None)
check(np.array_equal(g["T"], m["T"]), "merge: numpy.genfromtxt (for tables with words) reads the same")
check(m.dtype.names == ("N", "seed", "k", "T", "collisions"), "merge: names %s" % (m.dtype.names,))
check(len(m) == 4 and all(close(row["T"], runs[(int(row["N"]), int(row["seed"]))][0]) for row in m),
      "merge: one row per run, T as each run printed")

rec = load("record.dat")
check(rec.dtype.names[:4] == ("time", "coll_per_particle", "N", "eps") and len(rec) >= 12, "watch --record: names, rows")
twoNeps = 2 * rec["N"] * rec["eps"]
check(bool(np.all(np.abs(twoNeps - np.round(twoNeps)) <= 2 * rec["N"] * 5e-7)) and
      bool(np.all((np.round(twoNeps) - rec["N"]) % 2 == 0)),
      "watch --record: 2 N eps is a whole number of the parity of N (N - 2 N_left)")

# ASE: both frames of the trajectory, and the single frame.
frames = read("traj.xyz", index=":")
check(len(frames) == 2, "traj.xyz: %d frames in ASE, expected 2" % len(frames))
for k, (atoms, tag) in enumerate(zip(frames + [read("one.xyz")], ["frame0", "frame1", "frame1"])):
    rows = printed[tag]
    xyv = np.array([r[1:5] for r in rows], float)
    names = [r[5] for r in rows]
    check(len(atoms) == 61, "xyz %d: 61 particles" % k)
    check(close(atoms.positions[:, :2], xyv[:, :2]) and bool(np.all(atoms.positions[:, 2] == 0)), "xyz %d: positions" % k)
    check(close(atoms.arrays["velo"][:, :2], xyv[:, 2:4]), "xyz %d: velocities (velo)" % k)
    check(list(atoms.arrays["name"]) == names, "xyz %d: species names (name)" % k)
    want = ["H" if n == "heavy" else "He" for n in names]
    check(atoms.get_chemical_symbols() == want, "xyz %d: species k as element k (H heavy, He light)" % k)
    check(np.array_equal(atoms.get_masses(), np.where(np.array(names) == "heavy", 3.0, 1.0)), "xyz %d: masses" % k)
    check(bool(np.all(atoms.arrays["radius"] == 0.5)), "xyz %d: radii" % k)
W, H = float(printed["box"][0][0]), float(printed["box"][0][1])
check(close(np.diag(frames[1].cell[:2, :2]), [W, H]) and close(frames[1].info["Time"], float(printed["box"][0][3])),
      "xyz: the box as the cell, the time as Time")

# gnuplot's point counts against numpy's rows.
counts = {}
for line in open("gnuplot.counts"):
    w = line.split()
    if w[0] == "index1":
        counts.setdefault("index1", []).append((float(w[1]), float(w[2])))
    else:
        counts[w[0]] = int(w[1])
for f in ["series.dat", "snap.dat", "table.dat", "S/N=30_seed=2.dat", "merged.dat", "record.dat"]:
    n = np.atleast_1d(load(f)).size
    check(counts.get(f) == n, "gnuplot reads %s: %s points, numpy %d rows" % (f, counts.get(f), n))
second = m[1]      # gnuplot's table keeps 6 significant digits
check(len(counts.get("index1", [])) == 1 and close(counts["index1"][0], [second["T"], second["collisions"]], 5e-6),
      "gnuplot: merge's index 1 is run 2")

print("python: %d failed" % failed)
PY
pystatus=$?
grep '^FAIL' python.out
grep -q '^FAIL' python.out && failed=$((failed + 1))
[ $pystatus -eq 0 ] || { fail "python3 exit status $pystatus"; tail -5 python.out; }
passed=$((passed + $(grep -c '^ok:' python.out)))
finish
