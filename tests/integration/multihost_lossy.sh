#!/usr/bin/env bash
# Three hosts, 10 % of the packets dropped at random each way on every host's link
# (nftables inside each host: a sample between two hosts crosses two lossy links, so
# ~19 % of datagrams are lost end to end): the lockstep run is still bit-identical to the
# localhost run, and reliable repair (10 ms heartbeats) keeps the cost of each lost
# packet to milliseconds. Prints the wall-time cost against a lossless run over the same
# links and the number of packets nft dropped.
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/netns_hosts.sh"
netns_require_nft
netns_create_hosts 3
# 2 trials of 1001 samples (a 2 s cycle at 500 Hz): ~1 s over clean links, ~25 s lossy.
args=(--set experiment.trials=2 --set experiment.sample_time_s=0.002 --set trajectory.move_time_s=1)
iterum run "$CONFIG" --out "$WORK/ref" --domain "$ITERUM_DOMAIN" "${args[@]}" > "$WORK/ref.log" 2>&1 ||
  fail "localhost run failed: $(cat "$WORK/ref.log")"
mh_run clean "$CONFIG" "${args[@]}"
clean=$MH_WALL
for h in 1 2 3; do netns_loss $h 10; done
mh_run lossy "$CONFIG" "${args[@]}"
lossy=$MH_WALL
drops=0
for h in 1 2 3; do
  d="$(netns_dropped $h)"
  echo "host $h ($(host_addr $h)): $d packets dropped"
  drops=$((drops + d))
done
for f in trials.csv trial_001.csv trial_002.csv; do
  cmp "$WORK/ref/$f" "$WORK/clean/$f" || fail "$f differs between localhost and three lossless hosts"
  cmp "$WORK/ref/$f" "$WORK/lossy/$f" || fail "$f differs under 10 % loss"
done
# 2002 steps, two samples each, 19 % end-to-end loss: about a thousand drops expected.
[ "$drops" -gt 500 ] || fail "only $drops packets dropped: the loss was not applied"
per_loss_ms="$(awk -v c="$clean" -v l="$lossy" -v d="$drops" 'BEGIN { printf "%.2f", 1000 * (l - c) / d }')"
awk -v p="$per_loss_ms" 'BEGIN { exit !(p < 100) }' || fail "each lost packet cost $per_loss_ms ms"
pass "10 % loss each way on every link: bit-identical; $drops packets dropped; run $clean s -> $lossy s (+$(awk -v c="$clean" -v l="$lossy" 'BEGIN { printf "%.2f", l - c }') s, $per_loss_ms ms per lost packet)"
