#!/usr/bin/env bash
# Reliable repair takes milliseconds: with 10 % of UDP packets dropped (nftables, inside
# a network namespace of our own, loopback UDP only), the lockstep run is still
# bit-identical to the in-process one, and each lost packet costs milliseconds, not the
# 3 s of Fast DDS' default heartbeat period.
source "$(dirname "$0")/lib.sh"
if [ "$(id -u)" -ne 0 ] || ! command -v nft > /dev/null || ! command -v ip > /dev/null; then
  echo "SKIP: needs root, iproute2 and nftables"; exit 77
fi
ns="iterum-loss-$ITERUM_DOMAIN-$$"
ip netns add "$ns" || { echo "SKIP: cannot create a network namespace"; exit 77; }
cleanup_hooks+=("ip netns delete $ns")
ip -n "$ns" link set lo up
args=(--domain "$ITERUM_DOMAIN" --set experiment.trials=2 --set experiment.sample_time_s=0.002
      --set dds.transport=udp)
iterum run "$CONFIG" --mode inprocess --out "$WORK/ref" "${args[@]}" > /dev/null
ns_run() {
  local t0 t1
  t0=$(date +%s.%N)
  ip netns exec "$ns" "$ITERUM_BIN" run "$CONFIG" --out "$WORK/$1" "${args[@]}" > "$WORK/$1.log" 2>&1 ||
    fail "$1 run failed: $(cat "$WORK/$1.log")"
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'
}
clean="$(ns_run clean)"
ip netns exec "$ns" nft -f - <<'NFT'
table inet iterum_loss {
  chain out {
    type filter hook output priority 0; policy accept;
    meta l4proto udp numgen random mod 100 < 10 counter drop
  }
}
NFT
lossy="$(ns_run lossy)"
drops="$(ip netns exec "$ns" nft list ruleset | sed -n 's/.*counter packets \([0-9]*\).*/\1/p')"
[ "${drops:-0}" -gt 100 ] || fail "only ${drops:-0} packets dropped: the loss was not applied"
for f in trials.csv trial_001.csv trial_002.csv; do
  cmp "$WORK/ref/$f" "$WORK/lossy/$f" || fail "$f differs under loss"
done
per_loss_ms="$(awk -v c="$clean" -v l="$lossy" -v d="$drops" 'BEGIN { printf "%.2f", 1000 * (l - c) / d }')"
awk -v p="$per_loss_ms" 'BEGIN { exit !(p < 100) }' || fail "each lost packet cost $per_loss_ms ms"
pass "10 % loss: bit-identical; $drops packets dropped; run ${clean} s -> ${lossy} s, ${per_loss_ms} ms per lost packet"
