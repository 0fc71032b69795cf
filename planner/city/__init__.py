"""Cities: one map for a whole city, its obstacles indexed and a coarse level over all of it.

Plans run on fine sub-maps built only along the coarse route (``plan``), kept by bytes.
"""
