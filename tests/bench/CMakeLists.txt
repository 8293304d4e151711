# Benchmarks: measured and printed by run_benchmarks.sh, results committed in doc/benchmarks.md.
# Not run by ctest (a benchmark is not a timed unit test).
add_executable(bench_gnss_io bench_gnss_io.cpp)
target_link_libraries(bench_gnss_io PRIVATE gss::gnss gss_warnings)

# One markdown row of statistics of a .pos file against truth, for run_side_by_side.sh.
add_executable(bench_eval bench_eval.cpp)
target_link_libraries(bench_eval PRIVATE gss::io gss_warnings)

# Sparse optimiser core: assembly / analyse / factorize / solve of an RTK-shaped graph, per ordering.
add_executable(bench_graph bench_graph.cpp)
target_link_libraries(bench_graph PRIVATE gss::graph gss_warnings)
