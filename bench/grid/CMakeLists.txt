# bench_grid
