# Sourced by the benchmark scripts.
#
# build_bench_binary brings build-bench/bench/mesoshock_bench up to date with the tree
# (configured once, Release, without the service and the tests; the build is incremental when
# nothing changed) and leaves its path in $bench.
build_bench_binary() {
  if [[ ! -f build-bench/CMakeCache.txt ]]; then
    cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DMESOSHOCK_BUILD_SERVICE=OFF \
      -DMESOSHOCK_BUILD_TESTS=OFF >/dev/null
  fi
  cmake --build build-bench --target mesoshock_bench -j2 >&2
  bench=build-bench/bench/mesoshock_bench
}

# require_positive_integers "OPTIONS" VALUE...: exits 2, naming OPTIONS, unless every VALUE is a
# positive integer.
require_positive_integers() {
  local options="$1"
  shift
  local value
  for value in "$@"; do
    if ! [[ "$value" =~ ^[1-9][0-9]*$ ]]; then
      echo "$options take positive integers (got '$value')" >&2
      exit 2
    fi
  done
}

# gas_step_time N STEPS THREADS [COMMAND PREFIX...]: the stepping wall time (s) of one
# `--run gas N STEPS THREADS` of $bench, run under the prefix if one is given (e.g. taskset).
gas_step_time() {
  local n="$1" steps="$2" threads="$3"
  shift 3
  "$@" "$bench" --run gas "$n" "$steps" "$threads" | grep -o 'step_wall_s=[0-9.e+-]*' |
    cut -d= -f2
}
