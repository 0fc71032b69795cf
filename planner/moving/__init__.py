"""Moving obstacles: tracks, their packing for kernels, and exact separation in time.

Built on core and geometry.
"""
