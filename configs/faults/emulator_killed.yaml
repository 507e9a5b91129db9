# docs/faults.md: "Zenoh peer disappears" / a child that dies — the emulator (the drives and the
# plant) SIGKILLed at 0.5 s. Expected: a protective stop naming the emulator; nothing from the
# drives after it.
inject: ["kill:process=emulator,at=0.5"]
seed: 0
