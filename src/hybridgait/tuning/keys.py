"""The tuning file's tables and keys, each with what it means: ``spec.load_tune`` accepts
exactly these (any other is refused), and the tuning file's reference page is generated from
them. A table's keys are ``KEYS[table]``; ``""`` is the file's top level.
"""

#: what each table is for
TABLES = {
    "": "the tuning run itself",
    "set": "fixed overrides of every walker: any scenario key = a value",
    "objective": "what a candidate is judged by: the range of unknown true slopes (terrain.slope_deg) it walks",
    "parameter": "the keys to tune ([[parameter]], repeatable)",
    "cma": "CMA-ES (Hansen's pycma), in the parameters scaled to [0, 1]",
}

KEYS = {
    "": {
        "name": "the tuning run's name (default: the file's name)",
        "description": "one line on what it tunes",
        "scenario": "the base scenario: a built-in name or a scenario file, relative to the tuning file",
        "steps": "steps each walker must walk to hold (default 20)",
    },
    "set": {},
    "objective": {
        "kind": '"slope_range" (the only one, and the default)',
        "start": "the grid of true slopes, deg: its first value (required)",
        "stop": "its last value, included (required)",
        "step": "its spacing (required)",
    },
    "parameter": {
        "key": "a scenario key, or an entry of a list key such as outputs.alpha_deg[1][2] (row, column, from 0)",
        "low": "the lower end of its range (the base scenario's value must lie in the range: the search starts there)",
        "high": "the upper end",
        "scale": '"linear" (default) or "log" (low > 0)',
    },
    "cma": {
        "population": "candidates per generation (default 8)",
        "generations": "generations (default 12; may grow between runs of the same folder)",
        "sigma": "the initial step, in the scaled units (default 0.2)",
        "seed": "the random seed (default 1)",
    },
}
