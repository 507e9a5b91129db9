# docs/faults.md: "isolated dropped RPDO/TPDO frames (1–5 %)" — 2 % of every frame in both
# directions. Expected: control continues on the latest sample, no stop, the drops counted.
inject: ["drop:probability=0.02"]
seed: 7
