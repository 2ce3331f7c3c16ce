#!/usr/bin/env bash
# Instructions per sample (callgrind's Ir) for the cases of
# crates/invariance-control/benches/instructions.rs: Ir of STEPS samples minus Ir
# of the set-up alone, divided by STEPS. Deterministic, unlike wall-clock time.
#
#   bash docs/benchmarks/callgrind.sh > docs/benchmarks/instructions.md
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo bench -p invariance-control --bench instructions --no-run 2>/dev/null
bin=$(ls -t target/release/deps/instructions-* | grep -v '\.d$' | head -1)

ir() { # case steps -> Ir
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$1" "$2" 2>&1 \
    | awk '/refs:/ {gsub(",", "", $4); print $4}'
}

per_step() { # case steps
  local base full
  base=$(ir "$1" 0)
  full=$(ir "$1" "$2")
  echo "| \`$1\` | $2 | $(( (full - base) / $2 )) |"
}

echo "| case | samples | instructions per sample |"
echo "|---|---|---|"
for state in none one two; do
  for law in standard euler novel smooth cbf_qp cbf_qp_reused; do
    n=1000; [[ $law == cbf_qp* ]] && n=50
    per_step "paper/$law/$state" $n
  done
done
for state in one_case_b two_case_b; do
  per_step "paper/novel/$state" 1000
  per_step "paper/smooth/$state" 1000
  per_step "paper/cbf_qp/$state" 50
done
for m in 3 7; do
  for l in 4 64 1024; do
    per_step "chains/novel/2/$m/$l" $(( l >= 1024 ? 20 : 200 ))
    per_step "chains/cbf_qp/2/$m/$l" $(( l >= 1024 ? 3 : 20 ))
  done
done
for r in 1 3; do
  per_step "chains/novel/$r/3/256" 50
  per_step "chains/cbf_qp/$r/3/256" 5
done
