"""Nonlinear time simulation: the judge of the linear and describing-function predictions."""
