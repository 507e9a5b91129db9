# Multi-sine excitation per joint.
type: multisine
params: {}
