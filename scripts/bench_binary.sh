# Sourced by the benchmark scripts: build_bench_binary brings build-bench/bench/mesoshock_bench
# up to date with the tree (configured once, Release, without the service and the tests; the
# build is incremental when nothing changed) and leaves its path in $bench.
build_bench_binary() {
  if [[ ! -f build-bench/CMakeCache.txt ]]; then
    cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DMESOSHOCK_BUILD_SERVICE=OFF \
      -DMESOSHOCK_BUILD_TESTS=OFF >/dev/null
  fi
  cmake --build build-bench --target mesoshock_bench -j2 >&2
  bench=build-bench/bench/mesoshock_bench
}
