"""Hand-made typed results of paper 2's evaluation, shared by the tests of its controls and claims."""

from __future__ import annotations

from devdraw.viewpoint.learning.results import ConditionSummary


def condition_summary(action: float, object: float, n: int = 20, world: float = 0.5) -> ConditionSummary:
    """One condition's imitation summary with these accuracies over ``n`` cycles (the recorded
    joints always right, both = action × object)."""
    return ConditionSummary(
        n=n,
        action_accuracy=action,
        object_accuracy=object,
        both_accuracy=action * object,
        world_success=world,
        reference_world_success=1.0,
        recorded_action_accuracy=1.0,
        recorded_object_accuracy=1.0,
        imitation_mse=0.01,
    )
