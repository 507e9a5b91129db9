"""Object indices and values of CiA 301/402 the bench uses (docs/architecture.md §3)."""

from drivers.codec.pdo import PdoEntry

DEVICE_TYPE = 0x1000
DEVICE_TYPE_SERVO = 0x00020192  # CiA 402, servo drive
ERROR_REGISTER = 0x1001
PREDEFINED_ERROR_FIELD = 0x1003
DEVICE_NAME = 0x1008
CONSUMER_HEARTBEAT = 0x1016
PRODUCER_HEARTBEAT = 0x1017
IDENTITY = 0x1018
ABORT_CONNECTION_OPTION = 0x6007
ERROR_CODE = 0x603F
CONTROLWORD = 0x6040
STATUSWORD = 0x6041
QUICK_STOP_OPTION = 0x605A
FAULT_REACTION_OPTION = 0x605E
MODES_OF_OPERATION = 0x6060
MODES_OF_OPERATION_DISPLAY = 0x6061
POSITION_ACTUAL = 0x6064
HOME_OFFSET = 0x607C
HOMING_METHOD = 0x6098
DIGITAL_OUTPUTS = 0x60FE  # sub 1 physical outputs: bit 0 "set brake" (CiA 402)
TARGET_POSITION = 0x607A
FOLLOWING_ERROR_WINDOW = 0x6065
FOLLOWING_ERROR_TIMEOUT = 0x6066
VELOCITY_ACTUAL = 0x606C
TARGET_TORQUE = 0x6071
MAX_TORQUE = 0x6072
MOTOR_RATED_TORQUE = 0x6076
TORQUE_ACTUAL = 0x6077
SOFTWARE_POSITION_LIMIT = 0x607D
TORQUE_OFFSET = 0x60B2
INTERPOLATION_TIME_PERIOD = 0x60C2
SUPPORTED_DRIVE_MODES = 0x6502

MODE_HOMING = 6
MODE_CST = 10  # cyclic synchronous torque
HOMING_ON_POSITION = 37  # 0x6098: the current position becomes the home offset (CiA 402)
HOMING_ON_POSITION_OLD = 35  # the same, its number before CiA 402-2 v4 (EPOS4 still takes it)
SET_BRAKE = 0x00000001  # 0x60FE:01 bit 0

# Abort connection option 0x6007 values (cia402.md; the EPOS4 column is the default).
ABORT_NO_ACTION, ABORT_FAULT, ABORT_DISABLE_VOLTAGE, ABORT_QUICK_STOP = 0, 1, 2, 3
# A following-error window of 0 or 0xFFFFFFFF switches the drive's check off (cia402.md).
FOLLOWING_ERROR_OFF = (0, 0xFFFFFFFF)

# The bench's PDO mapping (docs/architecture.md §3).
RPDO1_MAPPING = (
    PdoEntry(CONTROLWORD, 0, 16, signed=False),
    PdoEntry(TARGET_TORQUE, 0, 16, signed=True),
)
# RPDO2: the position demand, for the drive's following-error check (0x6065/0x6066); in CST
# it is no set-point (drivers.master.network sends it to one drive a cycle, in rotation).
RPDO2_MAPPING = (PdoEntry(TARGET_POSITION, 0, 32, signed=True),)
TPDO1_MAPPING = (
    PdoEntry(POSITION_ACTUAL, 0, 32, signed=True),
    PdoEntry(VELOCITY_ACTUAL, 0, 32, signed=True),
)
TPDO2_MAPPING = (
    PdoEntry(STATUSWORD, 0, 16, signed=False),
    PdoEntry(TORQUE_ACTUAL, 0, 16, signed=True),
)
