#!/usr/bin/env bash
# The seed paper's experiment: every configs/paper/*.json (and the
# outlier study in configs/paper/outliers/) run once with the given ibvs
# binary into results/paper/<case>/, then Figures 2 and 3 drawn there.
#   share/scripts/paper.sh [IBVS]        (default: ibvs on the PATH)
set -euo pipefail
ibvs=${1:-ibvs}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
out="$here/results/paper"
mkdir -p "$out"
for cfg in "$here"/configs/paper/*.json "$here"/configs/paper/outliers/*.json; do
  case_dir=$(basename "$cfg" .json)
  [ "$(basename "$(dirname "$cfg")")" = outliers ] && case_dir="outliers/$case_dir"
  summary=$("$ibvs" run "$cfg" --out "$out/$case_dir" --force)
  printf '%s\n' "$summary" | sed -n '1p;3p'  # status and depth error
done
/usr/bin/python3 "$here/share/plot/paper_figures.py" "$out"
if command -v gnuplot >/dev/null; then
  gnuplot -e "dir='$out'" "$here/share/plot/paper_fig2.gp"
  gnuplot -e "dir='$out'" "$here/share/plot/paper_fig3.gp"
  echo "wrote $out/figure2-gnuplot.png and $out/figure3-gnuplot.png"
fi
