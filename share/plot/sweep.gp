# Success rate (95 % Wilson interval) against a swept parameter, one line per
# estimator type, from an `ibvs sweep` folder:
#   gnuplot -e "dir='results/estimator-sweep'; param='monte_carlo.initial_rotation_sigma_deg'" share/plot/sweep.gp
# writes DIR/success_rate_gnuplot.png. Optional: types='true desired gpf' (the lines drawn).
# Exits non-zero with a message when dir or param is not given or DIR holds no sweep.csv.
if (!exists("dir")) { exit error "usage: gnuplot -e \"dir='DIR'; param='SWEPT.KEY'\" sweep.gp" }
if (!exists("param")) { exit error "sweep.gp: give param='SWEPT.KEY' (a column of " . dir . "/sweep.csv)" }
if (system("test -r '" . dir . "/sweep.csv' && echo yes") ne "yes") { exit error "sweep.gp: " . dir . "/sweep.csv not found (dir must be a folder of ibvs sweep)" }
if (!exists("types")) { types = "true desired constant noisy gpf ekf" }
# sweep.csv quotes JSON values that hold commas, which gnuplot's CSV reading
# splits: read it through Python's csv module as tab-separated text instead.
f = "< /usr/bin/python3 -c \"import csv,sys; [print('\\t'.join(r)) for r in csv.reader(open(sys.argv[1]))]\" '" . dir . "/sweep.csv'"
set datafile separator "\t"
set datafile columnheaders

# Only the types present in the file.
present = ""
do for [e in types] {
  stats f using (strcol("estimator_type") eq e ? 1 : 0) nooutput
  if (STATS_sum > 0) { present = present . " " . e }
}

set terminal pngcairo size 800,520 font ",10"
set output dir . "/success_rate_gnuplot.png"
set xlabel param noenhanced
set ylabel "success rate (%), 95 % Wilson interval"
set yrange [-3:103]
set grid
set offsets graph 0.04, graph 0.04, 0, 0
set key bottom left
plot for [e in present] f using (column(param)):(strcol("estimator_type") eq e ? 100*column("success_rate") : NaN):\
     (100*column("success_ci95_lo")):(100*column("success_ci95_hi")) with yerrorlines pointtype 7 title e
