# docs/faults.md: "following error beyond 0x6065 for 0x6066" — joint 6 runs into an obstacle 50 ms
# into the run (a mechanical stop where it is) while its reference moves on. Expected: drive 6
# faults with EMCY 0x8611 once its error has been past its window (joints[1].following_error,
# 0.15 rad) for 0x6066 (50 ms); a protective stop of every joint follows.
inject: ["locked:node=6,at=0.05"]
seed: 0
