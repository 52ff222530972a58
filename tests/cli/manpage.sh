# SPDX-License-Identifier: GPL-3.0-or-later
# manpage.sh — the man page demon(1) (docs/demon.1) and the command agree,
# so that neither drifts: every option that `demon --help` or a command's
# --help names has an entry on the page under that command, and every
# entry is an option the help names; the page's commands are those of
# `demon --help`; its ENVIRONMENT names the variables the sources read
# (getenv in src/, os.getenv in lua/); its version is the binary's; the exit
# statuses seen here are documented; and groff reads the page without a
# warning.
# Usage: bash manpage.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
page=$src/docs/demon.1

# same WHAT A B: the two files of words (one a line) hold the same set.
same() {
  sort -u "$2" >"$tmp/a"; sort -u "$3" >"$tmp/b"
  if cmp -s "$tmp/a" "$tmp/b"; then ok; else
    fail "$1: $(comm -23 "$tmp/a" "$tmp/b" | tr '\n' ' ')only on the page;" \
         "$(comm -13 "$tmp/a" "$tmp/b" | tr '\n' ' ')only in the help"
  fi
}

# The page's entries as "SCOPE<TAB>TAG": the tag line after each .TP, its
# font macro and roff escapes removed.  SCOPE is main (OPTIONS), the command
# (a .SS of COMMANDS), env (ENVIRONMENT) or exit (EXIT STATUS).
awk '
  /^\.SH/ { sub(/^\.SH +/, ""); gsub(/"/, ""); section = $0; scope = ""
            if (section == "OPTIONS") scope = "main"
            if (section == "ENVIRONMENT") scope = "env"
            if (section == "EXIT STATUS") scope = "exit"
            next }
  /^\.SS/ && section == "COMMANDS" { scope = $2; print "command\t" $2; next }
  /^\.T[PQ]/ { tag = 1; next }
  tag { tag = 0; sub(/^\.[A-Z]+ +/, ""); gsub(/\\-/, "-"); gsub(/\\f[BIRP]/, ""); gsub(/"/, "")
        print scope "\t" $0 }
' "$page" >"$tmp/entries"
grep -q "^main	--version" "$tmp/entries" && ok || fail "no entry for --version in OPTIONS: the page's layout changed?"

# options FILE: the options a text names (-x, --long), one a line.
options() { grep -oE '(^|[][ |(`])--?[A-Za-z][A-Za-z0-9-]*' "$1" | sed 's/^[^-]*//'; }

# The options of each command, page against help.  sweep and merge share
# one help text.  Every command takes --help (it has just printed it).
check_scope() {
  local name=$1; shift
  "$demon" "$@" --help >"$tmp/help" 2>&1 || fail "demon $* --help: exit status $?"
  { options "$tmp/help"; echo --help; } >"$tmp/help-options"
  : >"$tmp/page-options"
  for scope in $name; do
    awk -F'\t' -v s="$scope" '$1 == s { print $2 }' "$tmp/entries" | grep -oE '^--?[A-Za-z][^ ,]*' >>"$tmp/page-options"
  done
  same "options of ${name/ / and }" "$tmp/page-options" "$tmp/help-options"
}
check_scope main
check_scope bench bench
check_scope watch watch
check_scope "sweep merge" sweep

# The commands.
"$demon" --help | sed -n '/^commands:/,/^[^ ]/s/^  \([a-z]*\) .*/\1/p' >"$tmp/help-commands"
awk -F'\t' '$1 == "command" { print $2 }' "$tmp/entries" >"$tmp/page-commands"
[ -s "$tmp/help-commands" ] && ok || fail "demon --help lists no commands"
same "commands" "$tmp/page-commands" "$tmp/help-commands"

# The environment: the variables read in the sources, and the locale's
# (read by the C library's setlocale for watch's UTF-8).
grep -rhoE 'getenv\("[A-Za-z_][A-Za-z0-9_]*"\)' "$src/src" "$src/lua" | sed 's/.*("\(.*\)")/\1/' >"$tmp/source-env"
printf '%s\n' LC_ALL LC_CTYPE LANG >>"$tmp/source-env"
awk -F'\t' '$1 == "env" { print $2 }' "$tmp/entries" | tr ',' '\n' | tr -d ' ' >"$tmp/page-env"
same "environment variables (page vs sources)" "$tmp/page-env" "$tmp/source-env"

# The version on the .TH line.
version=$("$demon" --version | awk 'NR == 1 { print $2 }')
grep -qE "^\.TH DEMON 1 [0-9-]+ \"demon $version\"" "$page" && ok || fail "the .TH line does not say demon $version"

# The exit statuses seen: 0, 1 (a Lua error), 2 (a bad command line), 3
# (--safe's memory limit), and 128 + N (a signal); each has an entry.
status_documented() { awk -F'\t' -v t="$1" '$1 == "exit" && $2 == t { f = 1 } END { exit !f }' "$tmp/entries"; }
for run in "0:-e x=1" "1:-e error('x')" "2:--no-such-option" "2:bench --repeats 0" \
           "3:--safe --max-memory 4M -e local t = {} for i = 1, 1e7 do t[i] = i end"; do
  want=${run%%:*}
  args=${run#*:}
  case $args in   # a chunk after -e is one argument
    *" -e "*) timeout 60 "$demon" ${args%% -e *} -e "${args#* -e }" >/dev/null 2>&1 ;;
    *) timeout 60 "$demon" $args >/dev/null 2>&1 ;;
  esac
  got=$?
  [ "$got" -eq "$want" ] && status_documented "$got" && ok || fail "exit status $got of demon ${run#*:}: expected $want, documented"
done
status_documented "128 + N" && ok || fail "no entry for 128 + N under EXIT STATUS"

# groff reads the page without a warning (Debian's groff-base).
if command -v groff >/dev/null; then
  groff -man -ww -z "$page" 2>"$tmp/groff"
  [ $? -eq 0 ] && [ ! -s "$tmp/groff" ] && ok || fail "groff: $(cat "$tmp/groff")"
else
  fail "groff is missing (Debian package groff-base): the page cannot be checked"
fi

finish
