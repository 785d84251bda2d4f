"""Gymnasium environments of devdraw's worlds (needs gymnasium: ``pip install 'devdraw[gym]'``).

Importing this package registers them::

    import gymnasium as gym
    import devdraw.envs  # noqa: F401  (registers devdraw/…)

    env = gym.make("devdraw/DrawingTablet-v0", target="circle_R")

- ``devdraw/DrawingTablet-v0`` (:class:`~devdraw.envs.drawing.DrawingTabletEnv`): one NAO arm with
  a pen over paper 1's tablet, stepped one joint target a frame through the same motor model the
  experiments use.
- ``devdraw/Viewpoint-v0`` (:class:`~devdraw.envs.viewpoint.ViewpointEnv`, also needs the
  ``viewpoint`` extra): paper 2's imitative interaction cycle, one recorded step a step, through
  the same loop that records paper 2's datasets (imported when first made).
"""

from __future__ import annotations

from typing import Any

from gymnasium.envs.registration import register, registry

from devdraw.envs.drawing import DrawingTabletEnv

__all__ = ["DrawingTabletEnv", "ViewpointEnv"]

if "devdraw/DrawingTablet-v0" not in registry:
    register(id="devdraw/DrawingTablet-v0", entry_point="devdraw.envs.drawing:DrawingTabletEnv")
if "devdraw/Viewpoint-v0" not in registry:  # pymunk is imported only when the environment is made
    register(id="devdraw/Viewpoint-v0", entry_point="devdraw.envs.viewpoint:ViewpointEnv")


def __getattr__(name: str) -> Any:
    if name == "ViewpointEnv":
        from devdraw.envs.viewpoint import ViewpointEnv

        return ViewpointEnv
    raise AttributeError(f"module 'devdraw.envs' has no attribute {name!r}")
