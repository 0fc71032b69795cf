"""A/B checks and sweeps, run by hand: a revision against the working tree, a setting swept.

Each is ``python -m bench.ab.NAME``; its docstring gives the command.
"""
