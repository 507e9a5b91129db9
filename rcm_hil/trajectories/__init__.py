"""Reference trajectories and the paper's motion envelope."""
