# python results/paper1/validation-tau-io/run.py  (from the repository root; writes runs/p1-validation-tau-io/)
"""Issue 11, validation seeds 100-104 only: the io layer's time constant (paper 1 gives none), 2 (the
default), 1 and 1.5, one process; each variant's wall time is its ``wall_time_s`` in ablation.json."""

from devdraw.drawing.ablation import write_ablation

VARIANTS = {"baseline": {}, "tau_io 1": {"network": {"tau_io": 1.0}}, "tau_io 1.5": {"network": {"tau_io": 1.5}}}

if __name__ == "__main__":
    print(
        write_ablation(
            VARIANTS, seeds=[100, 101, 102, 103, 104], out="runs/p1-validation-tau-io", processes=1, progress=False
        )
    )
