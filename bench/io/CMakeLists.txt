# bench_io
