# A drive's encoder freezes 0.3 s into the run (broken, or slipping on its shaft): position
# actual stays, velocity actual 0, while joint 5 goes on moving. Expected: the drive's
# following-error check sees its demand run away from the frozen position and faults (EMCY
# 0x8611); a protective stop of every joint follows.
inject: ["encoder_frozen:node=5,at=0.3"]
seed: 0
