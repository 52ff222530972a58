# SPDX-License-Identifier: GPL-3.0-or-later
# fuzz.sh — the fuzz targets of tests/fuzz/, each for a short, fixed time.
#
#   checkpoint  dm_load: any bytes are refused, naming the file, or give a
#               sim that runs, saves and loads again (tests/fuzz/checkpoint.c)
#   config      demon.new: any table makes a sim or raises "demon.new: ..."
#               (tests/fuzz/config.c)
#
# Built with clang -fsanitize=fuzzer,address,undefined from the sources;
# each target first replays every input kept in tests/fuzz/corpus/NAME/
# (crashes found once, and seeds), then fuzzes for FUZZ_SECONDS (default
# 20) from a fixed seed.  Checkpoints whose checksum is made right are
# fuzzed too (tests/fuzz/checkpoint.c, "forged"; DEMON_FUZZ_FORGED=0 turns
# them off) and tests/fuzz/corpus/checkpoint-forged/ replayed: a forged
# file that loads must pass the reader's check as it stands and keep every
# total finite over 10^3 collisions ("loads but makes no sense");
# tests/lua/forged.lua forges checkpoints systematically as well.  Any
# crash, sanitizer report, leak or hang fails
# the test, and the input that did it is copied to tests/fuzz/found/ to be
# kept in the corpus as a regression.
# Usage: bash fuzz.sh path/to/demon
demon=${1:?usage: bash fuzz.sh path/to/demon}
demon=$(cd "$(dirname "$demon")" && pwd)/$(basename "$demon")
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../fuzz/build.sh"
seconds=${FUZZ_SECONDS:-20}
if [ "${DEMON_FUZZ_FORGED-1}" = 0 ]; then unset DEMON_FUZZ_FORGED; else export DEMON_FUZZ_FORGED=1; fi
command -v clang >/dev/null || { echo "FAIL: clang is needed (and libclang-rt-14-dev)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Every check of UBSan, nonnull-attribute included: state.c's put and get
# skip an empty array (a sim without separators) rather than pass memcpy
# a NULL; the input that found it is kept in tests/fuzz/corpus/checkpoint/.
flags="-O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
build_objects clang "$flags" "$tmp/obj" "$demon" >"$tmp/build.log" 2>&1 ||
  { echo "FAIL: building the objects:"; cat "$tmp/build.log"; exit 1; }
for t in checkpoint config; do
  link_with clang "-O1 -g -fsanitize=fuzzer,address,undefined" "$tmp/obj" \
    "$fuzz_root/tests/fuzz/$t.c" "$tmp/$t" >>"$tmp/build.log" 2>&1 ||
    { echo "FAIL: linking $t:"; cat "$tmp/build.log"; exit 1; }
done

# Seeds for the checkpoint reader: real checkpoints of varied sims, in both
# modes (a leading byte 0: as is, 1: with the checksum made right).
mkdir -p "$tmp/seeds/checkpoint" "$tmp/seeds/config"
(cd "$tmp" && "$demon" -e '
  local function save(name, c)
    local s = demon.new(c)
    s:run { collisions = 200 }
    s:save("seed-" .. name)
  end
  local two = { { name = "a", count = 12 }, { name = "b", mass = 3, diameter = 0.7, count = 9 } }
  save("plain", { species = { { name = "a", count = 20 } }, packing = 0.1 })
  save("walls", { species = two, packing = 0.2, walls = { bottom = { sawtooth = 1 } },
                  separators = { { x = 0.5, from = 0.3 } }, flux = true })
  save("periodic", { species = two, packing = 0.2, walls = { left = "periodic", right = "periodic" } })
  save("gravity", { species = two, packing = 0.1, gravity = 0.2, tc = 1e-3 })
  save("drag", { species = two, packing = 0.1, drag = 0.01, flux = true,
                 walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },
                 separators = { { x = 0.5, from = 0.4 } } })
  save("plate", { species = two, packing = 0.1, gravity = 0.3,
                  walls = { bottom = { vibrating = { amplitude = 0.3, frequency = 0.5, restitution = 0.9 } },
                            top = { vibrating = { amplitude = 0.1, frequency = 2, waveform = "sawtooth" } } },
                  separators = { { x = 0.5, from = 0.4 } } })
') || { echo "FAIL: cannot make the seeds"; exit 1; }
for f in "$tmp"/seed-*; do
  { printf '\000'; cat "$f"; } >"$tmp/seeds/checkpoint/raw-$(basename "$f")"
  { printf '\001'; cat "$f"; } >"$tmp/seeds/checkpoint/fixed-$(basename "$f")"
done
printf '\004\001\004\001\004\003\001\000\000\012\004\002' >"$tmp/seeds/config/one"

failed=0
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
replay() {
  local t=$1 kept=$2
  compgen -G "$kept/*" >/dev/null || return 0
  if ! "$tmp/$t" -timeout=10 -rss_limit_mb=2048 "$kept"/* >"$tmp/$t.replay" 2>&1; then
    echo "FAIL: $t: an input kept in ${kept#"$fuzz_root"/} fails again:"
    tail -40 "$tmp/$t.replay"
    failed=1
  fi
}
for t in checkpoint config; do
  kept="$fuzz_root/tests/fuzz/corpus/$t"
  replay "$t" "$kept"
  [ "$t" = checkpoint ] && [ -n "${DEMON_FUZZ_FORGED:-}" ] && replay "$t" "$kept-forged"
  mkdir -p "$tmp/work-$t" "$tmp/found-$t"
  if ! "$tmp/$t" -seed=1 -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="$tmp/found-$t/" -print_final_stats=1 \
       "$tmp/work-$t" "$tmp/seeds/$t" "$kept" >"$tmp/$t.log" 2>&1; then
    echo "FAIL: $t: the fuzzer found a failure:"
    grep -E "ERROR|SUMMARY|runtime error|==[0-9]+==|abort|a refusal|an error|does not" "$tmp/$t.log" | head -20
    tail -30 "$tmp/$t.log"
    mkdir -p "$fuzz_root/tests/fuzz/found"
    cp "$tmp/found-$t"/* "$fuzz_root/tests/fuzz/found/" 2>/dev/null &&
      echo "(the input is in tests/fuzz/found/: add it to tests/fuzz/corpus/$t once fixed)"
    failed=1
  else
    runs=$(grep -oE "stat::number_of_executed_units: *[0-9]+" "$tmp/$t.log" | grep -oE "[0-9]+$")
    echo "$t: ${runs:-?} inputs in ${seconds} s, no failure"
  fi
done
exit $failed
