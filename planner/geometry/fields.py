"""Fields over the grid: the repulsive potential and the step cost it gives.

The clearance field they start from is :mod:`planner.geometry.clearance_field`.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL

__all__ = ["PotentialCost", "repulsive_potential", "step_cost_multiplier"]


def repulsive_potential(
    clearance_m: np.ndarray, danger_distance_m: float, floor_m: float
) -> np.ndarray:
    """The APF repulsion ``0.5 * (1/d - 1/rho)**2`` for ``d < rho``, else 0 (unit gain).

    ``d`` is the clearance, held at ``floor_m`` or above so that the field stays finite.

    >>> repulsive_potential(np.array([1.0, 2.0, 6.0, 9.0]), 6.0, 1.0).round(4)
    array([0.3472, 0.0556, 0.    , 0.    ])
    """
    d = np.maximum(clearance_m, floor_m)
    potential = 0.5 * (1.0 / d - 1.0 / danger_distance_m) ** 2
    return np.where(d < danger_distance_m, potential, 0.0)


class PotentialCost(NamedTuple):
    """What weights an A* step: the repulsion's ``weight`` and the danger band's.

    A cell's factor is ``1 + weight * repulsion + band_weight * [clearance < danger_m]``
    (:func:`step_cost_multiplier`). The band's weight is the price of a metre flown within
    the danger distance, in metres of length: the share of length there is what it buys down.
    """

    danger_m: float
    floor_m: float
    weight: float
    band_weight: float = 0.0


def step_cost_multiplier(clearance_m: np.ndarray, cost: PotentialCost) -> np.ndarray:
    """Per-cell factor (float32) applied to A* step lengths (:class:`PotentialCost`).

    One pass over the cells (:func:`_step_factors`) in the float32 arithmetic of
    :func:`repulsive_potential`, the band added in float64 before the factor is rounded to
    float32: the numbers of ``1 + weight * repulsive_potential(...) + band``, bit for bit.

    >>> step_cost_multiplier(np.array([1.0, 6.0]), PotentialCost(6.0, 1.0, 2.0)).round(4)
    array([1.6944, 1.    ], dtype=float32)
    >>> step_cost_multiplier(np.array([1.0, 6.0]), PotentialCost(6.0, 1.0, 2.0, 0.1)).round(4)
    array([1.7944, 1.    ], dtype=float32)
    """
    clearance = np.ascontiguousarray(clearance_m, dtype=np.float32)
    out = np.empty(clearance.shape, dtype=np.float32)
    rates = np.array([cost.danger_m, cost.floor_m, 1.0 / cost.danger_m, cost.weight], np.float32)
    _step_factors(clearance.reshape(-1), rates, float(cost.band_weight), out.reshape(-1))
    return out


@numba.njit(**IEEE_KERNEL)
def _step_factors(clearance, rates, band_weight, out):
    """``out[i] = 1 + weight * 0.5 * (1/d - 1/rho)**2 (d < rho) + band (clearance < rho)``.

    ``rates`` are rho, the floor of ``d``, ``1/rho`` and the weight, in float32; ``d`` is the
    clearance held at the floor. The repulsion is float32 throughout, the band float64.
    """
    danger, floor, inverse, weight = rates[0], rates[1], rates[2], rates[3]
    one, half, zero = np.float32(1.0), np.float32(0.5), np.float32(0.0)
    for i in range(clearance.size):
        c = clearance[i]
        d = c if c > floor else floor
        potential = zero
        if d < danger:
            x = one / d - inverse
            potential = half * (x * x)
        band = band_weight if c < danger else 0.0
        out[i] = np.float32(np.float64(one + weight * potential) + band)
