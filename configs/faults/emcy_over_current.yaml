# docs/faults.md: "EMCY from a drive (over-current 0x2310 …)" — node 5 detects an over-current at
# 0.3 s. Expected: EMCY 0x2310 on the wire, the drive in fault, a protective stop of the others.
inject: ["emcy:node=5,at=0.3,code=0x2310"]
seed: 0
