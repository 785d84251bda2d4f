"""Paper 2's learning: the CAE (cae), the training sequences (sequences), training (training),
the evaluation (evaluation), the internal-state analyses, the report and the figures, and the
staged, resumable experiment that runs them (experiment)."""
