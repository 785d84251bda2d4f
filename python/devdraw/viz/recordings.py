"""A saved ``.rrd`` recording read back (rerun's ``rerun.chunk.RrdReader``): its entities
(:func:`read_recording_entities`) and the views of its layout (:func:`read_recording_views`)."""

from __future__ import annotations

import os

__all__ = ["read_recording_entities", "read_recording_views"]


def read_recording_entities(path: str | os.PathLike[str]) -> dict[str, int]:
    """Entity paths in a saved ``.rrd`` recording and how many rows each holds (rerun's
    ``rerun.chunk.RrdReader``); rerun's own properties are left out."""
    from rerun.chunk import RrdReader

    counts: dict[str, int] = {}
    for chunk in RrdReader(os.fspath(path)).stream().to_chunks():
        entity = chunk.entity_path
        if entity.startswith("/__"):
            continue
        counts[entity] = counts.get(entity, 0) + chunk.num_rows
    return counts


def read_recording_views(path: str | os.PathLike[str]) -> int:
    """How many views the layout saved with an ``.rrd`` recording holds (its blueprint's
    ``/view/…`` entities; 0 without a layout)."""
    from rerun.chunk import RrdReader

    reader = RrdReader(os.fspath(path))
    views: set[str] = set()
    for store in reader.blueprints():
        for chunk in reader.stream(store=store).to_chunks():
            parts = chunk.entity_path.strip("/").split("/")
            if len(parts) == 2 and parts[0] == "view":
                views.add(parts[1])
    return len(views)
