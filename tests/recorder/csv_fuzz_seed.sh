#!/bin/bash
# Seeds csv_fuzz: a 20-step flight log of the expert (snnpilot fly --log) and a setpoint profile.
set -euo pipefail
bin=$1 out=$2
"$bin" fly --controller expert --seconds 0.04 --log "$out/flight.csv" >/dev/null
printf 't,roll,pitch,yaw_rate\n0,0,0,0\n1,10,0,0\n' >"$out/profile.csv"
