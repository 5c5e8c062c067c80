"""Design agents: optimizers over the scoop design vector and the per-pair design runner."""
