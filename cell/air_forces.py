"""What one step of the air field gives (``cell.air_field.AirField``): the forces on every
link (``LinkForces``) and the strips' generalized forces and the grippers' reactions
(``StepForces``), and the comparison the compiled step is checked by (``same_forces``)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class LinkForces(NamedTuple):
    """The air forces on every link of K strips of N links (``AirField.link_forces``)."""

    suction: NDArray[np.complex128]
    """Laws 2-5 (K, N), complex x + i z in S (N); zero on links off the footprints."""
    jet: NDArray[np.complex128]
    """The jet and its vibration, laws 6 and 8 (K, N), at the link centres (N); zero on links
    whose centre is over a face."""
    suction_moment: FloatArray
    """The suction's moment about each link's centre (K, N), about -y_S like the joints
    (N m): it acts at the link's weight centroid (law 3), sigma along the link from its
    centre, so the moment is sigma Im(conj(e) f)."""


class StepForces(NamedTuple):
    """One step's air forces on K strips of N links."""

    total: NDArray[np.complex128]
    """Suction + jet + vibration on every link (K, N), complex x + i z in S (N)."""
    gen: FloatArray
    """The strips' generalized forces J^T F (K, nq)."""
    reaction_S: FloatArray | None
    """The suction's reaction on each gripper, rows [tau; f] (K, 6) in S about the gripper
    body's origin (N m, N); None if no gripper has suction."""
    moment: FloatArray
    """The suction's moment about each link's centre (K, N), about -y_S (N m): with
    ``total`` at the link centres, the air's load on each link (``LinkForces``)."""


def same_forces(a: StepForces, b: StepForces | None) -> bool:
    """The same values (a zero's sign aside), NaN where NaN."""
    if b is None or (a.reaction_S is None) != (b.reaction_S is None):
        return False
    eq = np.array_equal
    return eq(a.total, b.total) and eq(a.gen, b.gen) and eq(a.moment, b.moment) and (
        a.reaction_S is None or eq(a.reaction_S, b.reaction_S))
