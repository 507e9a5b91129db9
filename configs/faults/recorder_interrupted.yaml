# docs/faults.md: "recorder stopped with SIGINT/SIGTERM" — SIGINT at 0.5 s. Expected: the file ends
# with a valid summary whose counts are the messages in it, none lost; the run, its recording
# gone, stops naming the recorder.
inject: ["interrupt:process=recorder,at=0.5"]
seed: 0
