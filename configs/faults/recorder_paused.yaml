# docs/faults.md: "recorder too slow for the telemetry rate" and "a bus member that stops reading" —
# the recorder SIGSTOPped at 0.5 s until the run's end (the run resumes what it paused when its
# loop ends), at most 8 s of wall time: more cycles than its bus connections hold (2,731
# bursts each) at any speed above 0.34x real time, so that a loaded machine stalls it too.
# Expected: the controller neither waits nor changes (the golden values of a clean lockstep
# run); the bus drops what it sends to the stalled member and counts it; the recording says
# what it lost, the same count.
inject: ["pause:process=recorder,at=0.5,duration=8"]
seed: 0
