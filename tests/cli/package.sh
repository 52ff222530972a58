# SPDX-License-Identifier: GPL-3.0-or-later
# package.sh — demon installs like a Debian tool.  `cmake --install` into a
# scratch prefix puts the binary, the man page, the scenarios and the docs in
# place (the docs, a DEP-5 copyright and the changelog in share/doc/demon);
# `cpack -G DEB` makes demon_VERSION_ARCH.deb, which lintian (where it is
# installed) passes without a tag, even pedantic, and whose Depends name the
# package of every shared library the binary needs (and are installed
# here); dpkg installs that .deb into a scratch root (its own admin folder,
# so the machine's packages are untouched and no root is needed), where the
# installed demon says its version, runs -e code and runs a scenario found
# relative to its own prefix, with the same output as the build's; dpkg
# then removes it, leaving no file behind.
# Usage: bash package.sh path/to/demon   (the demon of a configured build folder)
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
build=$(dirname "$demon")
[ -f "$build/CPackConfig.cmake" ] || { echo "FAIL: $build is not a configured build folder"; exit 1; }

scenario=(maxwell_demon.lua 100 3 300)
"$demon" "$src/scenarios/${scenario[0]}" "${scenario[@]:1}" | grep -v ' collisions in ' >"$tmp/scenario.want"
version=$("$demon" --version)

# check_installed WHAT BIN MANPAGE: the installed demon at BIN works, and
# finds the scenarios and docs from its own prefix.
check_installed() {
  local what=$1 bin=$2 man=$3 share doc
  share=$(dirname "$bin")/../share/demon
  doc=$(dirname "$bin")/../share/doc/demon
  [ -x "$bin" ] && ok || { fail "$what: no executable $bin"; return; }
  [ "$("$bin" --version)" = "$version" ] && ok || fail "$what: --version says '$("$bin" --version)', the build '$version'"
  local n
  n=$("$bin" -e 'print(demon.new{ species = { { name = "a", count = 37 }, { name = "b", count = 5 } }, packing = 0.05 }:count())')
  [ "$n" = 42 ] && ok || fail "$what: demon.new{...}:count() printed '$n', expected 42"
  [ -f "$doc/docs/lua-api.md" ] && [ -f "$doc/README.md" ] && ok || fail "$what: the docs are not under share/doc/demon/"
  [ -f "$share/scenarios/paper/fig4.lua" ] && ok || fail "$what: the scenarios are not under share/demon/"
  [ ! -e "$share/docs" ] && [ ! -e "$share/README.md" ] && ok || fail "$what: documentation outside share/doc/demon"
  [ ! -e "$doc/docs/demon.1" ] && [ ! -e "$doc/docs/screens.sh" ] && ok \
    || fail "$what: the man page's source or docs/screens.sh installed among the docs"
  # the license, machine-readable (DEP-5), and a changelog dpkg can read
  head -1 "$doc/copyright" 2>/dev/null | grep -qx 'Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/' \
    && grep -q '^License: GPL-3+$' "$doc/copyright" && ok || fail "$what: no DEP-5 copyright with GPL-3+ in $doc"
  local logged
  logged=$(zcat "$doc/changelog.gz" 2>/dev/null | dpkg-parsechangelog -l - -S Version 2>/dev/null)
  [ "$logged" = "$(printf '%s\n' "$version" | awk 'NR == 1 { print $2 }')" ] && ok \
    || fail "$what: the changelog's last version is '$logged', the binary's $version"
  if [ -f "$man" ] && zcat -f "$man" | cmp -s - "$src/docs/demon.1"; then ok
  else fail "$what: the man page $man is missing or differs from docs/demon.1"; fi
  (cd "$tmp" && "$bin" "$share/scenarios/${scenario[0]}" "${scenario[@]:1}") >"$tmp/scenario.got" 2>&1
  if [ $? -eq 0 ] && cmp -s <(grep -v ' collisions in ' "$tmp/scenario.got") "$tmp/scenario.want"; then ok
  else fail "$what: the installed ${scenario[*]} differs from the build's:"; diff "$tmp/scenario.want" "$tmp/scenario.got" | head; fi
}

# cmake --install, with a prefix of our choosing.
cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log" 2>&1 && ok \
  || { fail "cmake --install:"; cat "$tmp/install.log"; }
check_installed "cmake --install" "$tmp/prefix/bin/demon" "$(ls "$tmp"/prefix/share/man/man1/demon.1* 2>/dev/null)"

# The .deb.
(cd "$build" && cpack -G DEB -B "$tmp/deb") >"$tmp/cpack.log" 2>&1 || { fail "cpack -G DEB:"; cat "$tmp/cpack.log"; }
debs=("$tmp"/deb/demon_*.deb)
[ ${#debs[@]} -eq 1 ] && [ -f "${debs[0]}" ] && ok || { fail "cpack made no demon_*.deb"; finish; exit 1; }
deb=${debs[0]}
[ "$(dpkg-deb -f "$deb" Package)" = demon ] && ok || fail "the package is not called demon"
[ "$(dpkg-deb -f "$deb" Version)" = "$(printf '%s\n' "$version" | awk 'NR == 1 { print $2 }')" ] && ok \
  || fail "the package's version $(dpkg-deb -f "$deb" Version) is not the binary's"

# What Debian's policy asks of a package, as lintian checks it, its
# pedantic and informational tags included: no tag at all.
maintainer=$(dpkg-deb -f "$deb" Maintainer)
case $maintainer in *@localhost*|"") fail "the maintainer '$maintainer' has no real mail host" ;; *) ok ;; esac
# A sanitizer build is not what ships: it is built without the hardening
# flags (they clash with the sanitizers), so its package is not given to lintian.
if grep -q '^DEMON_SANITIZE:BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null; then
  echo "note: a sanitizer build: the package's check by lintian is made on the release build only"
elif command -v lintian >/dev/null; then
  lintian -I -E --pedantic "$deb" >"$tmp/lintian.out" 2>&1
  if grep -E '^[EWIPXO]: ' "$tmp/lintian.out" >"$tmp/lintian.tags"; [ ! -s "$tmp/lintian.tags" ] \
     && ! grep -qiE '^(internal error|lintian: )' "$tmp/lintian.out"; then ok
  else fail "lintian on $(basename "$deb"):"; sed 's/^/    /' "$tmp/lintian.out"; fi
else
  echo "note: lintian is not installed: the package's check by lintian is skipped (apt-get install lintian)"
fi

# Its dependencies: a package for each library the binary needs, installed here.
depends=$(dpkg-deb -f "$deb" Depends)
names=$(printf '%s\n' "$depends" | tr ',' '\n' | sed 's/^ *\([^ (]*\).*/\1/')
for p in liblua5.4-0 libgsl27 libncursesw6; do
  printf '%s\n' "$names" | grep -qx "$p" && ok || fail "Depends lacks $p: $depends"
done
mkdir "$tmp/x" && dpkg-deb -x "$deb" "$tmp/x"
for soname in $(readelf -d "$tmp/x/usr/bin/demon" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
  path=$(ldd "$tmp/x/usr/bin/demon" | awk -v s="$soname" '$1 == s && $2 == "=>" { print $3 }')
  owner=$(dpkg -S "$path" 2>/dev/null || dpkg -S "$(realpath "$path")" 2>/dev/null)
  owner=${owner%%:*}
  printf '%s\n' "$names" | grep -qx "$owner" && ok || fail "the binary needs $soname ($path, package '$owner'), not in Depends: $depends"
done
for p in $names; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" && ok || fail "Depends names $p, not installed here"
done

# dpkg -i into a scratch root, then dpkg -r.  The scratch database holds no
# package, so the dependencies (checked above against this machine) are
# forced; not being root is forced too (a developer's run).
root=$tmp/root
mkdir -p "$root/var/lib/dpkg/info" "$root/var/lib/dpkg/updates" "$root/var/lib/dpkg/triggers"
touch "$root/var/lib/dpkg/status" "$root/var/lib/dpkg/available"
dpkg_root() { dpkg --root="$root" --log=/dev/null --force-depends --force-not-root "$@" >>"$tmp/dpkg.log" 2>&1; }
dpkg_root -i "$deb" && ok || { fail "dpkg -i:"; cat "$tmp/dpkg.log"; }
check_installed "dpkg -i" "$root/usr/bin/demon" "$root/usr/share/man/man1/demon.1.gz"
dpkg_root -r demon && ok || { fail "dpkg -r:"; cat "$tmp/dpkg.log"; }
left=$(find "$root" -path "$root/var/lib/dpkg" -prune -o ! -type d -print)
[ -z "$left" ] && ok || fail "dpkg -r left files: $left"

finish
