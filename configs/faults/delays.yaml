# docs/faults.md: "delayed or reordered frames" — 5 % of every frame in both directions arrives
# 2 ms (two cycles of bench time) late, after frames sent meanwhile. Expected: no stop, the
# latest sample per COB-ID wins, every delayed frame arrives, no time reversal in the log.
inject: ["delay:delay=0.002,probability=0.05"]
seed: 3
