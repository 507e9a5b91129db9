# docs/faults.md: "drive heartbeat stops mid-run" — node 6 goes silent at 0.3 s (heartbeat, TPDOs,
# EMCY: a cut wire). Expected: a protective stop of all joints naming node 6, within the
# heartbeat budget (its TPDOs stop too, so the missing-TPDO limit usually fires first).
inject: ["silent:node=6,at=0.3"]
seed: 0
