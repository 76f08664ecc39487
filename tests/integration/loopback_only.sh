#!/usr/bin/env bash
# A localhost run keeps all DDS traffic on loopback or shared memory. The run happens in
# a network namespace of our own that also has an "external" interface (a dummy with an
# address that exists only there); afterwards not one packet may have left through it.
source "$(dirname "$0")/lib.sh"
make_probe_namespace lo || { echo "SKIP: needs root and iproute2 for a network namespace"; exit 77; }
run_in_ns() {
  ip netns exec "$ns" "$ITERUM_BIN" run "$CONFIG" --out "$WORK/$1" --domain "$ITERUM_DOMAIN" \
    --set experiment.trials=2 --set experiment.sample_time_s=0.002 "${@:2}" > "$WORK/$1.log"
  [ "$(tail -n +2 "$WORK/$1/trials.csv" | wc -l)" -eq 2 ] || fail "the $1 run did not complete"
}

before="$(tx)"
run_in_ns run
after="$(tx)"
[ "$after" -eq "$before" ] || fail "$((after - before)) packets left through the external interface"
echo "no packet on the external interface ($before -> $after)"

# Control, after the measured run (so its kernel IGMP chatter cannot count there): with
# Fast DDS' builtin transports (a plain XML profile) packets do leave: the probe works.
cat > "$WORK/builtin.xml" <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="builtin_transports" is_default_profile="true">
      <rtps><name>builtin</name></rtps>
    </participant>
  </profiles>
</dds>
XML
before="$(tx)"
run_in_ns control --set dds.profiles_file="$WORK/builtin.xml"
after="$(tx)"
[ "$after" -gt "$before" ] || fail "control run sent nothing on ext0: the probe cannot see a leak"
echo "control (builtin transports): $((after - before)) packets on the external interface"
pass "loopback only; the probe sees a leak when there is one"
