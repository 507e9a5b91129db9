# docs/faults.md: "Zenoh peer disappears" — the emulator cuts its Zenoh link at 0.5 s, its process
# and its drives alive. Expected: motion is decided by CAN, not by Zenoh: no stop, the drives
# answer to the end; the gap is recorded (its telemetry ends there, an event says so) and the
# run, its recording incomplete, exits 1 saying why.
inject: ["disconnect:process=emulator,at=0.5"]
seed: 0
