// pmlab-bench --ratios: issue 16's figures in one run (index_bench_ratios.cpp).
#pragma once

#include <string>
#include <vector>

namespace pmlab::bench {

// Registers the benchmarks the ratios need for the back ends `specs`
// (the first is the reference: jensen).
void register_ratio_benchmarks(const std::vector<std::string>& specs);
// Runs what is registered and prints the ratio table after Google
// Benchmark's own output; returns main's exit status.
int run_and_print_ratios(const std::vector<std::string>& specs);

}  // namespace pmlab::bench
