//! Nothing here: the benchmarks are in `benches/`, the profiling programs in `examples/`.
