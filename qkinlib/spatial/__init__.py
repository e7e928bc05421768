"""Spatial serial arms: SE(3) kinematics, full-pose cases and Grover-seeded inverse kinematics.

* :class:`SpatialChain` (DH, modified DH, elementary transforms; batched ``fkine``,
  ``jacob0``, ``manipulability``), :func:`from_toolbox` and :func:`toolbox_model` for the
  Robotics Toolbox's models;
* :func:`spatial_case` -- a :class:`~qkinlib.problem.Case` for a full target pose (Table I's
  position and ``alpha_R`` x SO(3) geodesic squared); its marked set is counted exactly
  by splitting the chain;
* :func:`grover_seeded` -- Grover-seeded hybrid IK (:class:`Seeding`, :class:`SolveRecord`),
  and :func:`compare_ik`, which compares it with random starts and the Toolbox's restarts.
"""

from .case import SpatialCase, random_reachable_poses, spatial_case
from .chain import SpatialChain, from_toolbox, toolbox_model
from .ik import Seeding, SolveRecord, compare_ik, grover_seeded

__all__ = [
    "SpatialChain",
    "from_toolbox",
    "toolbox_model",
    "SpatialCase",
    "spatial_case",
    "random_reachable_poses",
    "Seeding",
    "SolveRecord",
    "grover_seeded",
    "compare_ik",
]
