#!/bin/sh
# run_fuzzer.sh FUZZER SECONDS WORK_DIR DICT SEED_DIR...
# Runs one libFuzzer reader harness for SECONDS from an empty working corpus in WORK_DIR/corpus
# (seeded from the SEED_DIRs, which are only read). Any crash, sanitizer report, leak, input
# taking over 10 s (a hang) or over 2 GB is a failure (non-zero exit); the input is kept in
# WORK_DIR/artifacts/. The final line of libFuzzer's statistics gives the executions.
set -eu
fuzzer=$1 seconds=$2 work=$3 dict=$4
shift 4
rm -rf "$work"
mkdir -p "$work/corpus" "$work/artifacts"
exec "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 -seed=1 \
  -dict="$dict" -print_final_stats=1 -artifact_prefix="$work/artifacts/" "$work/corpus" "$@"
