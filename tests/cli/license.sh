# SPDX-License-Identifier: GPL-3.0-or-later
# license.sh — demon says its license everywhere a user or a packager looks
# (issue 24, item 1): COPYING holds the full GPL-3 text, the README states
# GPL-3.0-or-later, `demon --version` names it, and every source file of the
# tree carries the line `SPDX-License-Identifier: GPL-3.0-or-later` (data
# files — the golden states, the fuzz corpus — COPYING itself, and the
# package's copyright and changelog, formats without comments, aside).
# Usage: bash license.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
tag='SPDX-License-Identifier: GPL-3.0-or-later'

# COPYING: the GPL, version 3, whole (its first and last sections).
if [ -f "$src/COPYING" ] && grep -q "GNU GENERAL PUBLIC LICENSE" "$src/COPYING" \
   && grep -q "Version 3, 29 June 2007" "$src/COPYING" \
   && grep -q "How to Apply These Terms to Your New Programs" "$src/COPYING" \
   && grep -q "<https://www.gnu.org/licenses/why-not-lgpl.html>" "$src/COPYING"; then ok
else fail "COPYING is missing or is not the full text of the GPL, version 3"; fi
if [ -f /usr/share/common-licenses/GPL-3 ]; then
  cmp -s "$src/COPYING" /usr/share/common-licenses/GPL-3 && ok \
    || fail "COPYING differs from /usr/share/common-licenses/GPL-3"
fi

grep -q 'GPL-3\.0-or-later' "$src/README.md" && grep -q '(COPYING)' "$src/README.md" && ok \
  || fail "README.md does not state GPL-3.0-or-later with a link to COPYING"

"$demon" --version >"$tmp/version" || fail "demon --version failed"
grep -q '^License GPL-3\.0-or-later ' "$tmp/version" && ok \
  || fail "demon --version states no license: $(cat "$tmp/version")"

# The files of the tree: git's list in a checkout, every file otherwise (a
# source tarball), the build folders and data aside.
if git -c safe.directory='*' -C "$src" rev-parse --git-dir >/dev/null 2>&1; then
  git -c safe.directory='*' -C "$src" ls-files >"$tmp/files"
else
  (cd "$src" && find . -path ./.git -prune -o -path './build*' -prune -o -path ./out -prune \
     -o -type f -print | sed 's|^\./||') >"$tmp/files"
fi
data='^(COPYING|cmake/git-commit\.txt|packaging/(copyright|changelog)|tests/data/.*|tests/fuzz/corpus/.*)$'
checked=0
while IFS= read -r f; do
  [[ $f =~ $data ]] && continue
  [ -f "$src/$f" ] || continue                 # deleted, not yet committed
  if head -n 3 "$src/$f" | grep -q "$tag"; then checked=$((checked + 1)); continue; fi
  fail "$f: no '$tag' in its first three lines"
done <"$tmp/files"
[ "$checked" -gt 100 ] && ok || fail "only $checked files carry the SPDX line: the list of files is wrong?"

finish license
