"""Rough ground: how many steps a walker survives (metastability, Byl and Tedrake, IJRR 28(8),
2009). A metastability file (``spec``) names a walker and random ground at several roughness
values; ``run.run_metastability`` measures the mean first-passage time by Monte Carlo
(``first_passage``: censored walks, Garwood's interval) and by the Markov chain over a mesh of
the post-impact states (``markov``), each walker's steps walked by ``walkers``.
"""

from .run import run_metastability
from .spec import MetastabilityError, MetastabilitySpec, builtin_names, load_metastability

__all__ = ["MetastabilityError", "MetastabilitySpec", "builtin_names", "load_metastability", "run_metastability"]
