# SPDX-License-Identifier: GPL-3.0-or-later
# build.sh — compile the engine, the analysis numerics and the Lua binding
# from the sources, for the programs that tests link against them directly
# (the fuzz targets, the watchdog's test).  Not a test itself.
#
#   source tests/fuzz/build.sh
#   build_objects CC "FLAGS" OUTDIR path/to/demon    -> OUTDIR/DIR_NAME.o
#   link_with CC "FLAGS" OUTDIR program.c OUT         -> OUT
#
# The generated embedded_lua.c is taken from beside the demon binary (the
# build folder), so that the objects are those of that very build.
fuzz_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)

lua_cflags() { pkg-config --cflags lua5.4 2>/dev/null || echo -I/usr/include/lua5.4; }
lua_libs() { pkg-config --libs lua5.4 2>/dev/null || echo -llua5.4; }

common_flags() {
  echo "-std=c11 -D_POSIX_C_SOURCE=200809L -I$fuzz_root/src/engine -I$fuzz_root/src/analysis" \
       "-I$fuzz_root/src/lua -I$fuzz_root/src $(lua_cflags)"
}

build_objects() {
  local cc=$1 flags=$2 out=$3 demon=$4
  local embedded version
  embedded=$(dirname "$demon")/embedded_lua.c
  # The version as CMake passes it to the engine, from project().
  version=$(sed -n 's/^project(demon VERSION \([0-9.]*\).*/\1/p' "$fuzz_root/CMakeLists.txt")
  [ -f "$embedded" ] || { echo "build.sh: no $embedded beside $demon"; return 1; }
  mkdir -p "$out"
  local src
  for src in "$fuzz_root"/src/engine/*.c "$fuzz_root"/src/analysis/*.c "$fuzz_root"/src/util/*.c "$fuzz_root"/src/lua/*.c "$embedded"; do
    echo "$src"
  done | xargs -P "$(nproc)" -I{} sh -c \
    "$cc $flags $(common_flags) -DDEMON_VERSION=\\\"$version\\\" -c {} -o $out/\$(basename \$(dirname {}))_\$(basename {} .c).o" ||
    return 1
}

link_with() {
  local cc=$1 flags=$2 out=$3 program=$4 exe=$5
  # shellcheck disable=SC2086
  $cc $flags $(common_flags) "$program" "$out"/*.o $(lua_libs) -lgsl -lgslcblas -lm -o "$exe"
}
