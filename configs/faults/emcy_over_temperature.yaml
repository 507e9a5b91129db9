# docs/faults.md: "EMCY from a drive (… over-temperature 0x4210 …)" — node 7 overheats at 0.3 s.
# Expected: EMCY 0x4210 on the wire, the drive in fault, a protective stop of the others.
inject: ["emcy:node=7,at=0.3,code=0x4210"]
seed: 0
