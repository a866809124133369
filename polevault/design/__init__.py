"""Design questions: robust optimisation and parameter sweeps."""
