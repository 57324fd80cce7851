set terminal pngcairo size 900,600
set output 'docs/reproduction-lee-teng/example1_mse.png'
set logscale y
set format y '%.0e'
set xlabel 'epoch'
set ylabel 'MSE'
set grid
set title 'Example 1: Gaussian from 17 small Gaussians'
plot 'docs/reproduction-lee-teng/example1_mse.dat' using 1:2 with lines lw 2 title '17 Gaussians, sigma 1.2'
