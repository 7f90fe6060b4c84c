"""The `collinear` task family as a PettingZoo environment, in the manner of MPE2's task
modules: ``from formation_env.pettingzoo import collinear_v0; collinear_v0.parallel_env()``."""

from formation_env.pettingzoo._make import constructors

raw_env, parallel_env, env = constructors("collinear", "collinear_v0", __name__)

__all__ = ["env", "parallel_env", "raw_env"]
