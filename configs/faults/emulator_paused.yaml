# docs/faults.md: "any process of a lockstep run paused or slowed" — the emulator SIGSTOPped at
# 0.3 s for 0.8 s of wall time (more than twice the 300 ms heartbeat timeout). Expected in
# lockstep: nothing; the run is slower, its controller values the same as a clean run's.
inject: ["pause:process=emulator,at=0.3,duration=0.8"]
seed: 0
