# PID baseline with anti-windup and a filtered derivative.
type: pid
params: {}
