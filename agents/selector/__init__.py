"""The scoop selector (SPEC §2): labelled voxel data from rollouts, the VoxNet-style CNN, selection."""
