"""Analyses on the models: flutter sweeps, static aeroelasticity (more follow)."""
