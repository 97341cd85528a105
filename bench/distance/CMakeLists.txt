# bench_distance
