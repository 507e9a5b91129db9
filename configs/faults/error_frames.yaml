# docs/faults.md: "error-passive error frames" — a stuff error on 1 % of the drives' frames (every
# node sees the error frame, then the retransmitted frame). Expected: counted and recorded,
# control goes on, no stop.
inject: ["error_frame:probability=0.01,from=drives"]
seed: 3
