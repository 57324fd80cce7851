set terminal pngcairo size 900,600
set output 'docs/reproduction-lee-teng/example2_mse.png'
set logscale y
set format y '%.0e'
set xlabel 'epoch'
set ylabel 'MSE'
set grid
set title 'Example 2: step function'
plot 'docs/reproduction-lee-teng/example2_mse.dat' using 1:2 with lines lw 2 title 'FNN, 9 rules', 'docs/reproduction-lee-teng/example2_mse.dat' using 1:3 with lines lw 2 title 'FNN, 16 rules', 'docs/reproduction-lee-teng/example2_mse.dat' using 1:4 with lines lw 2 title 'FNN5, 9 rules'
