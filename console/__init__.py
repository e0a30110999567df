"""The viser 3-D scene of the operator console (arrives with the console issue)."""
