"""Runtime services: the compile cache, budgets, progress, outputs, validation, statuses, extras."""
