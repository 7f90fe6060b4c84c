"""PettingZoo environments, one module per task family (``shape_v0``, ``collinear_v0``,
``u_trap_v0``, ``cooperative_v0``, ``adaptive_v0``, ``sensor_network_v0``), each with
``parallel_env()``, ``env()`` (AEC) and ``raw_env``; the generic
``formation_env.envs.parallel_env(scenario=...)`` takes any scenario."""

from formation_env.pettingzoo import adaptive_v0, collinear_v0, cooperative_v0, sensor_network_v0, shape_v0, u_trap_v0

__all__ = ["adaptive_v0", "collinear_v0", "cooperative_v0", "sensor_network_v0", "shape_v0", "u_trap_v0"]
