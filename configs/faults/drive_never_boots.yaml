# docs/faults.md: "drive never boots" — node 6 is dead from power-on: no boot-up, no frame at all.
# Expected: the master's boot timeout names node 6; the run fails before any drive is enabled.
inject: ["dead:node=6"]
seed: 0
