"""The self-model's budget ablations of results/paper1/ablation-self-model/ (10 seeds per arm, both
arms): ``python results/paper1/ablation-self-model/run.py`` writes ablation.md/.json/.csv into
runs/p1-self-model/."""

from devdraw.drawing.ablation import ABLATIONS, write_ablation

names = [
    "baseline",
    "twice the fast units (n_fast 40)",
    "four times the training (16,000 updates)",
    "twice the babbling (160 sequences)",
    "twice the recognition (1,000 iterations)",
    "twice the retraining (2,000 updates)",
]
if __name__ == "__main__":
    print(write_ablation({k: ABLATIONS[k] for k in names}, seeds=10, out="runs/p1-self-model", progress=False))
