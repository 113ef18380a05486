# The swimming speed predicted from a tail's Bode fit (fitbench predict --quantity speed --sigma) with
# its ±1σ band, against observed speeds (a CSV of f_Hz and U_mm_per_s, the noise given as sigma_mm_s).
# `kind` says what the observed speeds are, in the title and the legend: 'measured' (the default) or,
# for a dataset simulated by fitbench, 'synthetic'. Used by tools/run.sh:
#   gnuplot -e "predicted='P.csv'; measured='M.csv'; kind='synthetic'; sigma_mm_s=0.5; label='tail 1'; out='O.svg'" tools/plot_speed.gp
if (!exists("kind")) kind = 'measured'
set terminal svg size 860,520 dynamic noenhanced font 'sans,12' background rgb 'white'
set output out
set encoding utf8
set datafile separator ','
set grid
set key top right
set xlabel 'drive frequency f [Hz]'
set ylabel 'swimming speed U [mm/s]'
set title 'fitbench: speed of '.label.', 3.3 V square wave: predicted from the Bode fit, and '.kind.' speeds'
set style fill transparent solid 0.25 noborder
plot predicted using 1:(1e3*($2-$3)):(1e3*($2+$3)) with filledcurves lc rgb '#d62728' title 'predicted ±1σ (from the fit)', \
     predicted using 1:(1e3*$2) with lines lw 2 lc rgb '#d62728' title 'predicted', \
     measured using 1:2:(sigma_mm_s) with yerrorbars pt 7 ps 0.6 lc rgb '#1f77b4' title sprintf('%s ±%g mm/s', kind, sigma_mm_s)
