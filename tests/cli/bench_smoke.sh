#!/usr/bin/env bash
# CI's short benchmark (issue 7): `spreadlab bench` on the 1,000-sphere scene runs, settles its
# bed, times 200 steps and prints one JSON object with the figure of merit. It checks that the
# bench works and reports what it should, never a time (benchmarks are not timed tests).
#   bench_smoke.sh SPREADLAB
set -euo pipefail
exe=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out=$("$exe" bench --scene spheres-1k --steps 200 --warmup 20 --threads 2 --json --cache-dir "$work/cache")
echo "$out"
fail() { echo "bench_smoke: $*" >&2; exit 1; }
for key in sphere_steps_per_second sphere_steps_per_cpu_second bytes_per_sphere contacts_per_sphere state_hash contact_lanes; do
  grep -q "\"$key\":" <<<"$out" || fail "no $key in the JSON"
done
grep -q '"steps":200[,}]' <<<"$out" || fail "steps is not 200"
# the JKR law's contacts in AVX-512 lanes where the CPU has AVX-512 (F, DQ, VL), else in AVX2
# lanes where it has AVX2, else one at a time
flags=$(grep -m1 '^flags' /proc/cpuinfo)
if grep -qw avx512f <<<"$flags" && grep -qw avx512dq <<<"$flags" && grep -qw avx512vl <<<"$flags"; then lanes=8
elif grep -qw avx2 <<<"$flags"; then lanes=4; else lanes=0; fi
grep -q "\"contact_lanes\":$lanes[,}]" <<<"$out" || fail "contact_lanes is not $lanes on this CPU"
# --contact-lanes 4 keeps them in AVX2 lanes, with the same state
narrow=$("$exe" bench --scene spheres-1k --steps 200 --warmup 20 --threads 1 --contact-lanes 4 --json --cache-dir "$work/cache")
if [ "$lanes" != 0 ]; then
  grep -q '"contact_lanes":4[,}]' <<<"$narrow" || fail "--contact-lanes 4: contact_lanes is not 4"
fi
grep -q '"spheres":1000[,}]' <<<"$out" || fail "spheres is not 1000"
rate=$(grep -o '"sphere_steps_per_second":[0-9.e+-]*' <<<"$out" | cut -d: -f2)
awk -v r="$rate" 'BEGIN { exit !(r > 0) }' || fail "sphere_steps_per_second = $rate is not positive"
# a second run reads the settled bed from the cache and steps to the same state
again=$("$exe" bench --scene spheres-1k --steps 200 --warmup 20 --threads 1 --json --cache-dir "$work/cache")
grep -q '"from_cache":true' <<<"$again" || fail "the second run did not use the cached bed"
h1=$(grep -o '"state_hash":"[0-9a-f]*"' <<<"$out"); h2=$(grep -o '"state_hash":"[0-9a-f]*"' <<<"$again")
[ "$h1" = "$h2" ] || fail "state hash differs between 2 threads ($h1) and 1 thread from the cache ($h2)"
h3=$(grep -o '"state_hash":"[0-9a-f]*"' <<<"$narrow")
[ "$h1" = "$h3" ] || fail "state hash differs between the widest lanes ($h1) and --contact-lanes 4 ($h3)"
echo "bench_smoke: ok ($rate sphere-steps/s)"
