"""Grid search: the one heap, the A* kernel and its working arrays, corridors, moves.

Built on core only; SIPP (in timed) reuses its heap and kernel helpers.
"""
