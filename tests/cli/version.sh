# SPDX-License-Identifier: GPL-3.0-or-later
# version.sh — `demon --version` names the git commit the binary was built
# from, and cmake/commit.cmake finds it in each kind of source tree: a git
# checkout (clean, then with an edited file: "-dirty"), a tarball made by
# `git archive` (the hash it wrote into cmake/git-commit.txt), and a tree
# with neither ("unknown").
# Usage: bash version.sh path/to/demon
demon=${1:?usage: bash version.sh path/to/demon}
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
git() { command git -c safe.directory='*' "$@"; }

# commit_of DIR: what cmake/commit.cmake finds for the sources in DIR.
commit_of() {
  rm -f "$tmp/commit.c"
  cmake -DSRC="$1" -DOUT="$tmp/commit.c" -P "$src/cmake/commit.cmake" || return 1
  sed -n 's/^const char demon_commit\[\] = "\(.*\)";$/\1/p' "$tmp/commit.c"
}

# The binary: its commit is the checkout's HEAD (when built from one).
version=$("$demon" --version)
built=$(printf '%s\n' "$version" | sed -n 's/^demon [0-9.]* (commit \([^,]*\), Lua 5\.4.*)$/\1/p')
[ -n "$built" ] && ok || fail "--version names no commit: $version"
if head=$(git -C "$src" rev-parse HEAD 2>/dev/null); then
  case $head in "${built%-dirty}"*) ok ;;
    *) fail "--version says commit $built, the sources are at $head (rebuild after a commit)" ;; esac
fi

# A git checkout of its own: clean, then edited.
mkdir -p "$tmp/repo/cmake"
cp "$src/cmake/commit.cmake" "$tmp/repo/cmake/"
echo one >"$tmp/repo/file"
git -C "$tmp/repo" init -q
git -C "$tmp/repo" add file cmake
git -C "$tmp/repo" -c user.name=t -c user.email=t@t commit -qm one
hash=$(git -C "$tmp/repo" rev-parse --short=12 HEAD)
got=$(commit_of "$tmp/repo")
[ "$got" = "$hash" ] && ok || fail "a clean checkout: '$got', expected '$hash'"
echo two >"$tmp/repo/file"
got=$(commit_of "$tmp/repo")
[ "$got" = "$hash-dirty" ] && ok || fail "an edited checkout: '$got', expected '$hash-dirty'"
echo untracked >"$tmp/repo/new"
echo one >"$tmp/repo/file"
got=$(commit_of "$tmp/repo")
[ "$got" = "$hash" ] && ok || fail "an untracked file is not an edit: '$got', expected '$hash'"

# A tarball from git archive: no .git, the hash written by export-subst.
if [ -n "${head:-}" ]; then
  mkdir "$tmp/archive"
  git -C "$src" archive HEAD | tar -x -C "$tmp/archive"
  got=$(commit_of "$tmp/archive")
  case $head in "$got"*) [ -n "$got" ] && ok || fail "git archive: no commit" ;;
    *) fail "git archive: '$got', expected a prefix of $head (is cmake/git-commit.txt export-subst?)" ;; esac
fi

# Neither: a copy of the sources with no .git and the placeholder unfilled.
mkdir -p "$tmp/plain/cmake"
cp "$src/cmake/commit.cmake" "$src/cmake/git-commit.txt" "$tmp/plain/cmake/"
got=$(commit_of "$tmp/plain")
[ "$got" = unknown ] && ok || fail "no git, no archive: '$got', expected 'unknown'"

finish
