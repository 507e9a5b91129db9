# docs/faults.md: "… N consecutive losses → stop" — every TPDO1 of node 6 (0x186) lost from its
# 300th on. Expected: a protective stop naming node 6 after safety.max_consecutive_missing
# cycles without its TPDO1.
inject: ["drop:ids=0x186,after=300,from=drives"]
seed: 0
