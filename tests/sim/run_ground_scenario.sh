#!/usr/bin/env bash
# Runs a scenario whose ground stations need tools: the simulator, then one
# `swarmsat-ground station` per station (the first with the operator's
# script), then the checker on everything they wrote.
#   run_ground_scenario.sh SIM GROUND CHECK SCENARIO OUT KEY SCRIPT STATION...
# With COMPARE_WITH=DIR in the environment, the event log and every
# station's log must also equal DIR's, byte for byte (same seed, same run).
set -u
sim=$1 ground=$2 check=$3 scenario=$4 out=$5 key=$6 script=$7
shift 7
rm -rf "$out"
mkdir -p "$out"
"$sim" "$scenario" --out "$out" --quiet >"$out/sim.txt" 2>&1 &
sim_pid=$!
tools=()
first=1
for st in "$@"; do
  sock="$out/ground/$st.sock"
  for _ in $(seq 1 400); do [ -S "$sock" ] && break; sleep 0.05; done
  args=(station --socket "$sock" --key "$key" --seq-file "$out/$st.seq" --log "$out/$st.jsonl")
  [ $first = 1 ] && args+=(--script "$script")
  first=0
  "$ground" "${args[@]}" </dev/null 2>"$out/$st.err" &
  tools+=($!)
done
wait $sim_pid
sim_rc=$?
tool_rc=0
for p in "${tools[@]}"; do wait "$p" || tool_rc=$?; done
cat "$out/sim.txt"
for st in "$@"; do echo "--- $st tool:"; cat "$out/$st.err"; done
if [ $sim_rc != 0 ]; then echo "swarmsat-sim exited $sim_rc"; exit 1; fi
if [ $tool_rc != 0 ]; then echo "a station tool exited $tool_rc"; exit 1; fi
"$check" "$out" "$key" "$@" || exit 1
if [ -n "${COMPARE_WITH:-}" ]; then
  for f in events.log "${@/%/.jsonl}"; do
    cmp "$COMPARE_WITH/$f" "$out/$f" || { echo "$f differs from $COMPARE_WITH/$f"; exit 1; }
  done
  echo "event log and station logs identical to $COMPARE_WITH"
fi
