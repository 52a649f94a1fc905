//! Shared helpers of the benchmarks (filled in by the benchmarks issue).
