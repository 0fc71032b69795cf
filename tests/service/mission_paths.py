"""The hand-made paths the export tests write, and the MAVLink commands their missions fly."""

from __future__ import annotations

import numpy as np

# Three points in Hamburg: lon east, lat north.
LON = np.array([9.99, 10.0, 10.01])
LAT = np.array([53.55, 53.56, 53.555])
ALTITUDE_M = 30.0
SPEED_MPS = 5.0

# Start, a wait of 6 s at the second point, a wait of 2.5 s at the goal before landing.
WAIT_LON = np.array([9.99, 10.0, 10.0, 10.01, 10.01])
WAIT_LAT = np.array([53.55, 53.56, 53.56, 53.555, 53.555])
WAIT_TIMES = np.array([0.0, 5.0, 11.0, 16.0, 18.5])

TAKEOFF, SPEED, WAYPOINT, LAND, LOITER = 22, 178, 16, 21, 19
