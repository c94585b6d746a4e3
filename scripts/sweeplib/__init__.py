"""The parameter sweep runner behind scripts/sweep (docs/sweeps.md)."""
