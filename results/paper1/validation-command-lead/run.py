# python results/paper1/validation-command-lead/run.py
# (from the repository root; writes runs/p1-validation-command-lead/)
"""Issue 11, validation seeds 100-104 only: the joint target sent to the motor leads the plan by 0
(the default when this ran), 1 or 2 frames (``recognition.command_lead``), one process; each
variant's wall time is its ``wall_time_s`` in ablation.json. Since 1 became the default, the
baseline is written out as 0."""

from devdraw.drawing.ablation import write_ablation

VARIANTS = {
    "baseline": {"recognition": {"command_lead": 0}},
    **{f"command_lead {k}": {"recognition": {"command_lead": k}} for k in (1, 2)},
}

if __name__ == "__main__":
    print(
        write_ablation(
            VARIANTS,
            seeds=[100, 101, 102, 103, 104],
            out="runs/p1-validation-command-lead",
            processes=1,
            progress=False,
        )
    )
