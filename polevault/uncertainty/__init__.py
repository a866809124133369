"""Uncertainty: the study, distributions, streams, the shared ensemble kernels, MC, PM, collocation, Sobol, clearance."""
