# docs/faults.md: "SDO abort or timeout during boot" — node 6 boots but answers no SDO request.
# Expected: the boot fails on the first object the master reads from node 6 (0x1000 device
# type), naming the node, the object and the timeout; nothing is enabled.
inject: ["sdo_silent:node=6"]
seed: 0
