# python results/paper1/validation-turning/run.py
# (from the repository root; writes runs/p1-validation-turning/)
"""Validation seeds 100-104 only: babbling that prefers a turning direction
(``babbling.turning_bias``, docs/drawing.md) at two magnitudes against the paper's time-reversible
babbling. The decision rule, written before the run, is in README.md."""

from devdraw.drawing.ablation import write_ablation

VARIANTS = {
    "baseline": {},
    "turning bias 0.5": {"babbling": {"turning_bias": 0.5}},
    "turning bias 1": {"babbling": {"turning_bias": 1.0}},
}

if __name__ == "__main__":
    print(
        write_ablation(
            VARIANTS,
            seeds=[100, 101, 102, 103, 104],
            out="runs/p1-validation-turning",
            processes=2,
            progress=False,
        )
    )
