"""Shared fixtures: small scenario texts for the world and binding tests."""

from __future__ import annotations

import pytest

BARE = """
name = "bare"
description = "A bare world for binding tests."
duration = 20.0
controller = "none"

[robots]
spawn = { count = 9, min = [0.0, 0.0], max = [200.0, 200.0], min_separation = 20.0 }
max_speed = 3.0
max_accel = 2.0
breaks = [{ robot = 2, at = 1.0 }]

[[targets]]
start = [640.0, 250.0]
velocity = [0.9, 0.0]
sine = { amplitude = [0.0, 160.0], omega = 0.01 }

[[obstacles]]
circle = { center = [300.0, 300.0], radius = 30.0 }

[[obstacles]]
u_shape = { center = [600.0, 450.0], width = 200.0, depth = 150.0, thickness = 20.0, opening = "west" }

[[obstacles]]
segment = { a = [100.0, 400.0], b = [200.0, 420.0] }

[noise]
position_std = 1.0
velocity_std = 0.1
"""


@pytest.fixture
def bare_text() -> str:
    return BARE


DESYNC = """
name = "desync"
description = "Worlds that end at different steps: random starts, sensing noise, a robot that breaks."
dt = 0.1
duration = 12.0
seed = 0
controller = "shape"

[robots]
spawn = { count = 4, min = [0.0, 0.0], max = [150.0, 150.0], min_separation = 30.0 }
max_speed = 5.0
max_accel = 20.0
breaks = [{ robot = 2, at = 1.5 }]

[[targets]]
start = [250.0, 75.0]

[formation]
shape = "v"
angle = 2.0943951023931953
spacing = 40.0

[noise]
position_std = 1.0

[options]
stop_on_success = true
reach_tolerance = 20.0
"""


@pytest.fixture
def desync_text() -> str:
    return DESYNC


def same(a: object, b: object) -> bool:
    """Exact equality of nested step outputs (dicts, tuples, lists, arrays, numbers), with
    NaN equal to NaN: an episode statistic that is undefined (never reached) is NaN in
    both of two identical runs."""
    import math

    import numpy as np

    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape or a.dtype != b.dtype:
            return False
        if a.dtype == object:
            return all(same(x, y) for x, y in zip(a.ravel(), b.ravel()))
        return bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and bool(a == b)
