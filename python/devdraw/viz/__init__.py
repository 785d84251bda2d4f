"""Streaming to the rerun viewer: the one package of devdraw that imports rerun.

A :class:`Viewer` is built from a mode: ``"off"`` (does nothing, cheaply), ``"save"`` (writes an
``.rrd`` recording to a path), ``"spawn"`` (starts a viewer process and streams to it) or
``"serve"`` (serves the recording over gRPC and a web viewer, on the loopback interface unless
another ``host`` is asked for; prints the page a browser opens). Its methods
log domain-free things at entity paths (``"camera/image"``, ``"joints/HeadYaw"``, ...) at the
current time set with :meth:`Viewer.set_time`. Rotations are (3, 3) matrices (columns = the
axes of the rotated frame); colours RGB(A) uint8 or floats in [0, 1].

Commands add ``--rerun off|spawn|serve|save PATH`` with :func:`add_rerun_argument` and turn it
into a viewer with :func:`viewer_from_arg`. A saved recording reads back with
``rerun.chunk.RrdReader(path)`` (see :func:`read_recording_entities`).

One module per idea: :mod:`~devdraw.viz.viewer` (:class:`Viewer`, :data:`MODES`),
:mod:`~devdraw.viz.arguments` (the ``--rerun`` option), :mod:`~devdraw.viz.recordings` (a saved
recording read back), :mod:`~devdraw.viz.conversions` (rotations and colours in rerun's terms) and
:mod:`~devdraw.viz.server` (rerun's server process for mode ``"serve"``). Every name of
:data:`__all__` is importable from here.
"""

from __future__ import annotations

from devdraw.viz.arguments import add_rerun_argument, viewer_from_arg
from devdraw.viz.conversions import matrix_to_quaternion
from devdraw.viz.recordings import read_recording_entities, read_recording_views
from devdraw.viz.viewer import MODES, Viewer

__all__ = [
    "MODES",
    "Viewer",
    "add_rerun_argument",
    "viewer_from_arg",
    "read_recording_entities",
    "read_recording_views",
    "matrix_to_quaternion",
]
