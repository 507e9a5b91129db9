# SYNC lost at a drive — node 7 sees no SYNC from 0.3 s on for 0.2 s, so it sends no TPDO.
# Expected: a protective stop naming node 7 after safety.max_consecutive_missing cycles.
inject: ["sync_lost:node=7,at=0.3,duration=0.2"]
seed: 0
