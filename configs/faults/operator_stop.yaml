# docs/faults.md: "operator stop (rcm-hil stop, Ctrl-C)" — SIGINT to the run at 0.5 s, as Ctrl-C in
# its terminal. Expected: the same protective stop as a fault, recorded as the operator's;
# every drive stopped, none re-enabled.
inject: ["interrupt:process=controller,at=0.5"]
seed: 0
