#!/usr/bin/env bash
# Runs a downlink scenario: the simulator, `swarmsat-ground downlink` on the
# one station, then the checker against the satellite's flash image.
#   run_downlink_scenario.sh SIM GROUND CHECK SCENARIO OUT KEY STATION NODE SAT_ID AFTER_S [MIN_RECORDS]
set -u
sim=$1 ground=$2 check=$3 scenario=$4 out=$5 key=$6 st=$7 node=$8 sat=$9 after=${10} min=${11:-1000}
rm -rf "$out"
mkdir -p "$out"
"$sim" "$scenario" --out "$out" --quiet >"$out/sim.txt" 2>&1 &
sim_pid=$!
sock="$out/ground/$st.sock"
for _ in $(seq 1 400); do [ -S "$sock" ] && break; sleep 0.05; done
"$ground" downlink --socket "$sock" --key "$key" --seq-file "$out/$st.seq" --sat "$sat" \
  --out "$out/downlink" --after-s "$after" --log "$out/downlink.jsonl" </dev/null 2>"$out/downlink.err" &
tool_pid=$!
wait $sim_pid
sim_rc=$?
wait $tool_pid
tool_rc=$?
cat "$out/sim.txt"
echo "--- downlink tool:"
cat "$out/downlink.err"
if [ $sim_rc != 0 ]; then echo "swarmsat-sim exited $sim_rc"; exit 1; fi
if [ $tool_rc != 0 ]; then echo "swarmsat-ground downlink exited $tool_rc"; exit 1; fi
"$check" "$out" "$node" "$min" || exit 1
