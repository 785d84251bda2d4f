"""Carries an unfinished `devdraw viewpoint` run from one machine to the next as a small folder.

The gated networks' full-profile trainings take longer than a working session, and the machine a
session runs on may not be there for the next one. A run folder already resumes from its files
(every stage is skipped when its output exists, a training resumes from its checkpoint); what
makes it too big to carry is its recordings (`dataset/`, `dataset_heldout/`: gigabytes), which the
run computes again from its seed in minutes. So:

    python results/paper2/baselines/carry.py pack RUN PACK      # RUN's files but the recordings
    python results/paper2/baselines/carry.py restore PACK RUN   # them back, the recordings remade

`pack` copies every file of RUN but the recordings, the internal states (`states.npz`, written
again by the evaluation) and the figures, writes the CAE without its optimiser's moments (its
training is over; the evaluation only encodes and decodes, so this is the same network in a
third of the space), and records a SHA-256 of every array of the recordings in `carry.json`.
`restore` copies the pack into RUN, rebuilds the recordings with the run's own dataset stage, and
refuses (exit 2, RUN left without them) unless every array is bit-identical to the packed
run's: only then do the carried CAE, features and checkpoints belong to these recordings. Then
run the run's command again (`devdraw viewpoint ... --out RUN`): it goes on from the checkpoints.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import sys
from pathlib import Path

RECORDINGS = ("dataset", "dataset_heldout")
LEFT_OUT = {"sequences.npz", "states.npz"}  # made again from the recordings, as the folders are
RECORD = "carry.json"


def digests(run: Path) -> dict[str, str]:
    """SHA-256 of every array of the run's recordings, by ``folder/file``."""
    out = {}
    for folder in RECORDINGS:
        for f in sorted((run / folder).glob("*.npy")):
            h = hashlib.sha256()
            with f.open("rb") as fh:
                while chunk := fh.read(1 << 24):
                    h.update(chunk)
            out[f"{folder}/{f.name}"] = h.hexdigest()
    return out


def pack(run: Path, dest: Path) -> None:
    import torch

    if not (run / "config.json").exists() or not all((run / d / "manifest.json").exists() for d in RECORDINGS):
        sys.exit(f"carry: {run} is not a run folder with its recordings")
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    for p in sorted(run.iterdir()):
        if p.is_dir() or p.name in LEFT_OUT or p.name.startswith("."):  # folders: the recordings, figures
            continue
        if p.name == "cae.pt":
            state = torch.load(p, map_location="cpu", weights_only=True)
            state["optimizer"], state["optimizer_settings"] = None, None
            torch.save(state, dest / p.name)
        else:
            shutil.copy2(p, dest / p.name)
    (dest / RECORD).write_text(json.dumps({"recordings": digests(run)}, indent=1) + "\n")
    size = sum(f.stat().st_size for f in dest.iterdir())
    print(f"packed {run} into {dest}: {len(list(dest.iterdir()))} files, {size / 2**20:.1f} MiB")


def restore(src: Path, run: Path) -> None:
    from devdraw.io import read_json
    from devdraw.viewpoint.learning.config import ViewpointConfig
    from devdraw.viewpoint.learning.experiment import ViewpointExperiment

    record = json.loads((src / RECORD).read_text())["recordings"]
    run.mkdir(parents=True, exist_ok=True)
    for p in sorted(src.iterdir()):
        if p.name != RECORD:
            shutil.copy2(p, run / p.name)
    config = ViewpointConfig.from_dict(read_json(run / "config.json"))
    ViewpointExperiment(config, run).dataset()
    got = digests(run)
    bad = sorted(k for k in record.keys() | got.keys() if record.get(k) != got.get(k))
    if bad:
        for d in RECORDINGS:
            shutil.rmtree(run / d, ignore_errors=True)
        print(f"carry: the recordings made here differ from the packed run's ({', '.join(bad)})", file=sys.stderr)
        sys.exit(2)
    print(f"restored {src} into {run}: the {len(got)} arrays of its recordings bit-identical to the packed run's")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    a = sub.add_parser("pack", help="RUN's files but the recordings, into PACK")
    a.add_argument("run", type=Path)
    a.add_argument("pack", type=Path)
    b = sub.add_parser("restore", help="PACK back into RUN, the recordings remade and checked")
    b.add_argument("pack", type=Path)
    b.add_argument("run", type=Path)
    args = p.parse_args()
    if args.command == "pack":
        pack(args.run, args.pack)
    else:
        restore(args.pack, args.run)


if __name__ == "__main__":
    main()
