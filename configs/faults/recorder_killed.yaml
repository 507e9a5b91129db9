# docs/faults.md: "recorder killed (SIGKILL) mid-run" — at 2 s. Expected: the run stops safely
# naming the recorder; the MCAP is readable up to its last complete chunk.
inject: ["kill:process=recorder,at=2"]
seed: 0
