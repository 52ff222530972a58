# SPDX-License-Identifier: GPL-3.0-or-later
# figures.sh — every figure of scenarios/paper/ to a journal's standard, in
# both sizes (size=paper and size=slide), from the smoke mode (seconds each):
#   * gnuplot renders each script without a word on its log (no warning,
#     no error: an empty autoscaled range, a bad command);
#   * every plot has an x and a y label, every map a colour-box label, and
#     no curve draws error bars from a column with no finite value
#     (figures_check.lua, beside this script, says how it reads the .gp);
#   * the slide files carry the suffix _slide beside the paper's;
#   * a size that does not exist is refused, naming size=.
# Without gnuplot (or without its pngcairo terminal) the scripts are still
# written and checked, not rendered.
# Usage: bash figures.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

render=0
gnuplot -e 'set terminal pngcairo' >/dev/null 2>&1 && render=1
[ $render -eq 1 ] || { echo "note: no gnuplot with pngcairo here: the scripts are checked, not rendered"; export DEMON_NO_GNUPLOT=1; }

start=$(date +%s)
for fig in fig1 fig2 fig3 fig4 fig5 fig6 fig7 fig8 flux theory isolated; do
  out=$tmp/$fig
  runs=()                              # the scripts that read point.lua's runs share them
  case $fig in fig2|fig3|fig4|flux|theory) runs=(runs="$tmp/runs") ;; esac
  for size in paper slide; do
    if "$demon" "$src/scenarios/paper/$fig.lua" smoke "$out" "${runs[@]}" size=$size >"$tmp/$fig.$size.out" 2>&1; then
      ok
    else
      fail "$fig.lua smoke size=$size: exit status $?"
      tail -5 "$tmp/$fig.$size.out"
    fi
  done
  # the paper's files and the slide's, side by side
  suffix=$(cd "$out" && ls ./*.gp | sed -n 's|^\./\(.*\)_slide\.gp$|\1|p' | head -1)
  [ -n "$suffix" ] && [ -s "$out/$suffix.gp" ] && ok || fail "$fig: no pair NAME.gp, NAME_slide.gp"
  if [ $render -eq 1 ]; then
    for gp in "$out"/*.gp; do
      png=$(sed -n "s/^set output '\(.*\)'$/\1/p" "$gp")
      [ -s "$out/$png" ] && ok || fail "$fig: $(basename "$gp") drew no $png"
    done
    # every log gnuplot wrote here (one per script: fig8.log, fig8b_slide.log)
    if cat "$out"/*.log 2>/dev/null | grep -qi 'warning\|error'; then
      fail "$fig: gnuplot complained:"
      grep -i 'warning\|error' "$out"/*.log
    else
      ok
    fi
  fi
  "$demon" "$src/tests/cli/figures_check.lua" "$out" >"$tmp/$fig.check" 2>&1 && ok || { fail "$fig: figures_check"; cat "$tmp/$fig.check"; }
done

# a size that does not exist: refused with the key's name, before any run
if "$demon" "$src/scenarios/paper/fig1.lua" smoke "$tmp/bad" size=poster >"$tmp/bad.out" 2>&1; then
  fail "size=poster accepted"
else
  grep -q "size=poster.*size=paper.*size=slide" "$tmp/bad.out" && ok || { fail "size=poster: message"; cat "$tmp/bad.out"; }
fi
[ ! -e "$tmp/bad/fig1.gp" ] && ok || fail "size=poster: fig1.gp written all the same"

finish "figures (in $(( $(date +%s) - start )) s)"
