"""Controller tuning for robustness: CMA-ES over scenario keys, each candidate judged on a
batch of walkers (``tune``), from tuning files (``spec``)."""
