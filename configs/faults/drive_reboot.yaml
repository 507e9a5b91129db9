# A drive that reboots mid-run (a watchdog, a power dip) — node 5 resets itself at 0.3 s:
# boot-up frame, pre-operational. Expected: a protective stop ("drive rebooted") naming node 5;
# the bench never re-enables it.
inject: ["reboot:node=5,at=0.3"]
seed: 0
