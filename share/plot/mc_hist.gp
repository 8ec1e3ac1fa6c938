# Iterations-to-converge and final depth-error histograms of an `ibvs mc` folder:
#   gnuplot -e "dir='results/four-points-mc'" share/plot/mc_hist.gp
# writes DIR/iterations_gnuplot.png and DIR/depth_error_gnuplot.png. Exits non-zero
# with a message when dir is not given or holds no trials.csv. (`ibvs plot DIR` draws
# the same and more with matplotlib.)
if (!exists("dir")) { exit error "usage: gnuplot -e \"dir='DIR'\" mc_hist.gp (DIR: a folder of ibvs mc)" }
f = dir . "/trials.csv"
if (system("test -r '" . f . "' && echo yes") ne "yes") { exit error "mc_hist.gp: " . f . " not found (dir must be a folder of ibvs mc)" }
set datafile separator comma
set datafile columnheaders
set terminal pngcairo size 700,450 font ",10"
set style fill solid 0.6 border -1
set ylabel "trials"

# stats leaves STATS_* undefined when no row is valid (no converged trial): that
# histogram is skipped with a note rather than failing on an undefined variable.
undefine STATS_*
stats f using (strcol("status") eq "converged" ? column("iterations") : NaN) nooutput
if (exists("STATS_max")) {
  w = (STATS_max > STATS_min) ? (STATS_max - STATS_min) / 30.0 : 1
  # Each box exactly one bin wide: by default a box stretches to its neighbours,
  # so with empty bins between them the boxes of sparse data overlap.
  set boxwidth w absolute
  set output dir . "/iterations_gnuplot.png"
  set xlabel "iterations to converge (converged trials)"
  plot f using (strcol("status") eq "converged" ? w * floor(column("iterations") / w) + w / 2 : NaN):(1) \
       smooth frequency with boxes notitle
} else {
  print "mc_hist.gp: no converged trial in " . f . ", so no iterations histogram"
}

undefine STATS_*
stats f using (column("depth_error_pct_mean")) nooutput
if (exists("STATS_max")) {
  w = (STATS_max > STATS_min) ? (STATS_max - STATS_min) / 30.0 : 1
  set boxwidth w absolute
  set output dir . "/depth_error_gnuplot.png"
  set xlabel "final depth error, mean over the points (%)"
  plot f using (w * floor(column("depth_error_pct_mean") / w) + w / 2):(1) smooth frequency with boxes notitle
} else {
  print "mc_hist.gp: no trial with a depth error in " . f . ", so no depth-error histogram"
}
