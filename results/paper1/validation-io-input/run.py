# python results/paper1/validation-io-input/run.py
# (from the repository root; writes runs/p1-validation-io-input/)
"""Validation seeds 100-104 only: the one-frame prediction horizon (``io_input``: the io layer
also driven by the input, so the output y_t sees the frames up to t - 1 instead of t - 2) against
the default, alone and with 40 fast units. The decision rule, written before the run, is in
README.md."""

from devdraw.drawing.ablation import write_ablation

VARIANTS = {
    "baseline": {},
    "io_input": {"network": {"io_input": True}},
    "io_input, 40 fast units": {"network": {"io_input": True, "n_fast": 40}},
}

if __name__ == "__main__":
    print(
        write_ablation(
            VARIANTS,
            seeds=[100, 101, 102, 103, 104],
            out="runs/p1-validation-io-input",
            processes=2,
            progress=False,
        )
    )
