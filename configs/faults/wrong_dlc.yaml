# docs/faults.md: "frame with wrong DLC" — five TPDO1 of node 6 arrive one byte short from 0.3 s on,
# then one RPDO1 to node 6 two bytes short at 0.5 s. Expected: the short TPDO1s are counted
# and recorded, not interpreted (no stop: five cycles without a sample are within
# safety.max_consecutive_missing); drive 6 does not process the short RPDO1 and answers it with
# EMCY 0x8210, which, as every EMCY, is a protective stop.
inject: ["truncate:ids=0x186,after=300,count=5,from=drives",
         "truncate:ids=0x206,after=500,count=1,length=2,from=controller"]
seed: 0
