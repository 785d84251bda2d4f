# python results/paper1/validation-babbling-pause/run.py
# (from the repository root; writes runs/p1-validation-babbling-pause/)
"""Issue 11, validation seeds 100-104 only: babbling that stops at each target it reaches for 0 (the
paper's way, the default), 3 or 10 frames (``babbling.pause``), for round 0's start jump; one
process; each variant's wall time is its ``wall_time_s`` in ablation.json."""

from devdraw.drawing.ablation import write_ablation

VARIANTS = {"baseline": {}, **{f"babbling pause {k}": {"babbling": {"pause": k}} for k in (3, 10)}}

if __name__ == "__main__":
    print(
        write_ablation(
            VARIANTS,
            seeds=[100, 101, 102, 103, 104],
            out="runs/p1-validation-babbling-pause",
            processes=1,
            progress=False,
        )
    )
