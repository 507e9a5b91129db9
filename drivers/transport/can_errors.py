"""SocketCAN error-frame classes and details (Linux <linux/can/error.h>), which python-can's
SocketCAN interface passes through as the arbitration id and data of an error frame: the one
home of the bits the port decodes and the virtual bus and its fault injector raise (python-can's
`interfaces/socketcan/constants.py` is the model). Only the ones the bench uses are named."""

# Error classes: bits of the error frame's id.
CAN_ERR_CRTL = 0x00000004  # controller problems, details in data[1]
CAN_ERR_PROT = 0x00000008  # protocol violations, details in data[2..3]
CAN_ERR_BUSOFF = 0x00000040
CAN_ERR_BUSERROR = 0x00000080
CAN_ERR_RESTARTED = 0x00000100  # the controller restarted after bus-off

CAN_ERR_DLC = 8  # an error frame always carries 8 data bytes

# data[1] of a CAN_ERR_CRTL frame
CAN_ERR_CRTL_RX_WARNING = 0x04
CAN_ERR_CRTL_TX_WARNING = 0x08
CAN_ERR_CRTL_RX_PASSIVE = 0x10
CAN_ERR_CRTL_TX_PASSIVE = 0x20

# data[2] of a CAN_ERR_PROT frame
CAN_ERR_PROT_STUFF = 0x04
