import os
import tempfile

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
# Results cached by the library (qkinlib.cache) go to a scratch directory during the
# tests, never into the repository's _build or the user's cache.
os.environ.setdefault("QKINLIB_CACHE_DIR", tempfile.mkdtemp(prefix="qkinlib-test-cache-"))


@pytest.fixture(scope="module")
def puma():
    """The Robotics Toolbox's Puma 560 as a SpatialChain (spatial tests)."""
    from qkinlib.spatial import from_toolbox, toolbox_model  # after MPLBACKEND is set

    return from_toolbox(toolbox_model("Puma560"))


@pytest.fixture(scope="module")
def small_case(puma):
    """An 18-qubit full-pose Puma case small enough for brute force (2**18 points)."""
    from qkinlib.spatial import random_reachable_poses, spatial_case

    poses, _ = random_reachable_poses(puma, 1, seed=4)
    return spatial_case(puma, poses[0], 3, tolerance=0.25, orientation_tolerance=0.6)
