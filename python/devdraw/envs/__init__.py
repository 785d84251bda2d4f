"""Gymnasium environments of devdraw's worlds (needs gymnasium: ``pip install 'devdraw[gym]'``).

Importing this package registers them::

    import gymnasium as gym
    import devdraw.envs  # noqa: F401  (registers devdraw/…)

    env = gym.make("devdraw/DrawingTablet-v0", target="circle_R")

- ``devdraw/DrawingTablet-v0`` (:class:`~devdraw.envs.drawing.DrawingTabletEnv`): one NAO arm with
  a pen over paper 1's tablet, stepped one joint target a frame through the same motor model the
  experiments use.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from devdraw.envs.drawing import DrawingTabletEnv

__all__ = ["DrawingTabletEnv"]

if "devdraw/DrawingTablet-v0" not in registry:
    register(id="devdraw/DrawingTablet-v0", entry_point="devdraw.envs.drawing:DrawingTabletEnv")
