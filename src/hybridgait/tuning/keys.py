"""The tuning file's tables and keys, each with what it means: ``spec.load_tune`` accepts
exactly these (any other is refused), and the tuning file's reference page is generated from
them. A table's keys are ``KEYS[table]``; ``""`` is the file's top level.
"""

#: what each table is for
TABLES = {
    "": "the tuning run itself",
    "set": "fixed overrides of every walker: any scenario key = a value",
    "objective": "what a candidate is judged by: the range of unknown true slopes (terrain.slope_deg) it walks, "
                 "the steps it walks before a fall on rough ground, the size of its basin of attraction, or the "
                 "fraction of random errors of the robot's parameters it walks",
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
        "kind": '"slope_range" (the default: the run of unknown true slopes held around the assumed one), "mfpt" '
                '(the mean first-passage time on rough ground, by Monte Carlo: steps per fall, one fall added so that '
                'it is finite where none falls), "basin" (the fraction of initial-state offsets around the '
                'candidate\'s settled gait that converge to a gait) or "parameter_errors" (the fraction of errors of '
                'the true robot\'s parameters, unknown to the controller, that walk every step)',
        "start": "slope_range: the grid of true slopes, deg: its first value (required)",
        "stop": "slope_range: its last value, included (required)",
        "step": "slope_range: its spacing (required)",
        "roughness_deg": "mfpt: the slope between footfalls is normal about the scenario's plane with this standard "
                         "deviation, deg (required)",
        "frame": 'mfpt: "base" (default) or "ground": what the walker measures its angles from (the metastability '
                 'file\'s terrain.frame; "ground" for a gait.guard = "switch")',
        "walkers": "mfpt: walkers per candidate (default 100), the same grounds for every candidate",
        "max_steps": "mfpt: the cap of each walk (default 200)",
        "seed": "mfpt: the first walker's terrain seed (default 1)",
        "axis": "basin, parameter_errors: [[objective.axis]], a sweep file's grid axes (key, values or start, stop "
                "and step or num): a basin's over initial-state offsets (initial.offset.q1_deg, initial.offset.dq1, "
                "...), parameter errors over the plant's keys (plant.scale.<p>)",
        "random": "basin, parameter_errors: [objective.random], a sweep file's random table (samples, seed) with "
                  "its [[objective.random.axis]] (key, low and high, or values): the same draws for every candidate",
        "basin": "basin: [objective.basin], a sweep file's basin table (center \"gait\" by default: the offsets "
                 "are taken around each candidate's own settled gait; settle_steps; early_exit)",
        "convergence": "basin: [objective.convergence], a sweep file's convergence table (tolerance, window): when a "
                       "walker counts as converged",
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
