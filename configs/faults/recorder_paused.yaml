# faults.md: "recorder too slow for the telemetry rate" and "a bus member that stops reading" —
# the recorder SIGSTOPped at 0.5 s for 2 s of wall time, more than its connections hold.
# Expected: the controller neither waits nor changes (the golden values of a clean lockstep
# run); the bus drops what it sends to the stalled member and counts it; the recording says
# what it lost, the same count.
inject: ["pause:process=recorder,at=0.5,duration=2"]
seed: 0
