"""Plotting: draws the results of aselin.analysis; never computes them."""
