"""The athlete: SI units, the Vaulter, and the model against real vaults."""
