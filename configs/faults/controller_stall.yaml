# docs/faults.md: "controller loop stalls while its heartbeat thread lives" — in a realtime run the
# control loop stops for 0.3 s at 0.5 s (no SYNC, no RPDO), the master's heartbeat thread goes
# on. Expected: each drive's RPDO timeout (100 ms) faults it, EMCY 0x8250, latched: a
# protective stop, never re-enabled. (In lockstep a stall costs nothing: bench time waits.)
inject: ["stall:process=controller,at=0.5,duration=0.3"]
seed: 0
