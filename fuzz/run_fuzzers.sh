#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang, ASan + UBSan), seeds each from the bad-input corpus
# (build/test-artifacts/bad_inputs, written by the e2e test BadInputCorpus) and semap's own
# files, runs each for SECONDS (default 600), and writes benchmarks/results/fuzzing.md.
# Findings (crash-*, leak-*, timeout-*) are kept in build-fuzz/findings/; once fixed, one is
# kept in fuzz/regressions/<harness>/, which seeds every later run (a harness replays a file
# given to it: build-fuzz/bin/fuzz_pcd fuzz/regressions/pcd/*).
# Usage: fuzz/run_fuzzers.sh [SECONDS] [PARALLEL] [HARNESS...]   (PARALLEL at a time, default 2;
#        default every harness; the table lists every harness's last run)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
parallel=${2:-2}
CC=clang CXX=clang++ cmake -G Ninja -S . -B build-fuzz -DSEMAP_FUZZ=ON -DSEMAP_BUILD_TESTS=OFF -DSEMAP_BUILD_BENCHMARKS=OFF >/dev/null
ninja -C build-fuzz fuzz_pcd fuzz_pcd_header fuzz_hdf5 fuzz_config fuzz_urdf fuzz_bag >/dev/null
bad=build/test-artifacts/bad_inputs
[[ -d $bad ]] || { echo "run the e2e test BadInputCorpus first (it writes $bad)"; exit 2; }
work=build-fuzz/corpus
mkdir -p $work/{pcd,pcd_header,hdf5,config,urdf,bag} build-fuzz/findings
cp $bad/*.pcd $work/pcd/; cp $bad/*.h5 $work/hdf5/; cp $bad/*.toml configs/*.toml tests/pipelines/*.toml $work/config/
cp $bad/*.urdf* $work/urdf/
cp $bad/*.bag $work/bag/
# the size fields' harness reads numbers first: seeds of zeros and of the corpus's lies
head -c 64 /dev/zero >$work/pcd_header/zeros
printf '\x00\x00\x00\x80\x00\x00\x00\x00\x00\x00\x00\x80\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x40\x08\x00\x00\x00' >$work/pcd_header/wraps
for d in fuzz/regressions/*/; do [[ -d $d ]] && cp "$d"* "$work/$(basename "$d")/" 2>/dev/null || true; done
run() {
  # libhdf5 asks malloc for what a corrupt header claims (17 GB seen); a stage never touches it,
  # but ASan's shadow would. As under a memory limit, allocations over 1 GB return NULL and
  # libhdf5 reports the file corrupt (docs/hardening.md).
  # The other harnesses must not allocate what a header claims: over 2 GB is a finding there.
  local malloc_limit=2048
  [[ $1 == hdf5 ]] && malloc_limit=65536
  LSAN_OPTIONS=suppressions=fuzz/lsan.supp ASAN_OPTIONS=allocator_may_return_null=1:max_allocation_size_mb=1024:suppressions=fuzz/asan.supp \
    build-fuzz/bin/fuzz_$1 -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=$malloc_limit -timeout=25 -print_final_stats=1 \
    -artifact_prefix=build-fuzz/findings/$1- $work/$1 >build-fuzz/$1.log 2>&1 || true
}
shift $(( $# < 2 ? $# : 2 ))
harnesses=("$@")
(( ${#harnesses[@]} )) || harnesses=(pcd pcd_header hdf5 config urdf bag)
for ((i = 0; i < ${#harnesses[@]}; i += parallel)); do
  for h in "${harnesses[@]:i:parallel}"; do run "$h" & done
  wait
done
{
  echo "# Fuzzing (libFuzzer, clang 14, ASan + UBSan)"
  echo
  echo "- date: $(date -u +%F)"
  echo "- machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores"
  echo "- command: \`fuzz/run_fuzzers.sh $seconds $parallel\` ($parallel harnesses at a time on the $(nproc) cores; seconds: how long each ran, \"stopped\" at a finding)"
  echo
  echo "| harness | seconds | executions | executions/s | coverage (edges) | corpus files | findings |"
  echo "|---|---|---|---|---|---|---|"
  for h in pcd pcd_header hdf5 config urdf bag; do
    log=build-fuzz/$h.log
    [[ -f $log ]] || continue
    ran=$(grep -o 'Done [0-9]* runs in [0-9]* second' $log | grep -o 'in [0-9]*' | grep -o '[0-9]*' || echo "stopped")
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' $log | grep -o '[0-9]*$' || echo 0)
    rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' $log | grep -o '[0-9]*$' || echo 0)
    cov=$(grep -o 'cov: [0-9]*' $log | tail -1 | grep -o '[0-9]*$' || echo 0)
    files=$(ls $work/$h | wc -l)
    found=$(ls build-fuzz/findings | grep -c "^$h-" || true)
    echo "| fuzz_$h | $ran | $execs | $rate | $cov | $files | $found |"
  done
} >benchmarks/results/fuzzing.md
cat benchmarks/results/fuzzing.md
