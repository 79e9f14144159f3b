"""Studies whose numbers the docs quote (each module says its command)."""
