"""Recording runs to MCAP and reading them back: schemas, recorder, reader."""
