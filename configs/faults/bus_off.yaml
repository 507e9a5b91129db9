# docs/faults.md: "bus-off" — the controller's CAN controller goes bus-off on its 1,500th frame
# (about 0.37 s into a lockstep run). Expected: a protective stop naming the bus-off; the bus is
# restarted so that the stop reaches every drive, which is never re-enabled.
inject: ["bus_off:after=1500,count=1,from=controller"]
seed: 0
