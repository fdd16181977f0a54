"""Gait design by direct collocation of the full dynamics (CasADi, IPOPT).

``model`` writes the robot's dynamics as CasADi expressions by tracing the simulator's kernels,
``schemes`` the collocation schemes, ``transcription`` one step as a nonlinear program,
``solve`` runs IPOPT on it and ``design`` turns a design file into it and back. CasADi is
imported by those modules only: a command that designs nothing does not load it.
"""

#: the collocation schemes, by name (``schemes.SCHEMES``); the first is the default
SCHEME_NAMES = ("radau", "hermite-simpson")
