"""The sweep file's tables and keys, each with what it means: ``spec.parse_sweep`` accepts
exactly these (any other is refused), and the sweep file's reference page is generated from
them. A table's keys are ``KEYS[table]``; ``""`` is the file's top level.
"""

#: what each table is for
TABLES = {
    "": "the sweep itself",
    "set": "fixed overrides for every walker: any scenario key or initial-state offset = a value",
    "axis": "grid axes ([[axis]], repeatable): their Cartesian product, the first axis slowest",
    "random": "seeded random samples, drawn once from numpy.random.default_rng(seed), samples per grid point",
    "random.axis": "random axes ([[random.axis]], repeatable)",
    "convergence": "when a walk that walked all its steps counts as converged to a gait",
    "maps": "the axes of the sweep's pictures (default: controller.kind in panels, the first two other "
            "grid axes as x and y)",
    "basin": "a basin sweep: initial-state offsets taken around a centre",
}

KEYS = {
    "": {
        "name": "the sweep's name, and its output folder's (default: the file's name)",
        "description": "one line on what the sweep is",
        "scenario": "the base scenario: a built-in name or a scenario file, relative to the sweep file (required)",
        "steps": "steps per walker (default: the scenario's simulation.steps)",
        "chunk_size": "walkers per task (default: chosen from the sweep's size and the workers)",
    },
    "set": {},
    "axis": {
        "key": "a scenario key or initial-state offset (initial.offset.q1_deg, initial.offset.dq1, ...; "
               "initial.offset.q_deg and initial.offset.dq take whole vectors)",
        "values": "the axis's values, listed (or start and stop)",
        "start": "the first value of an evenly spaced axis",
        "stop": "its last value (included)",
        "step": "the spacing (or num)",
        "num": "the number of values from start to stop, both included (or step)",
    },
    "random": {
        "samples": "random samples per grid point (default 1)",
        "seed": "the generator's seed (default 0)",
    },
    "random.axis": {
        "key": "a scenario key or initial-state offset, as for a grid axis",
        "values": "a uniform choice among these (or low and high)",
        "low": "uniform in [low, high): the lower bound",
        "high": "the upper bound",
    },
    "convergence": {
        "tolerance": "converged: every step-to-step relative change of the step time and of the pre-impact "
                     "state over the last window steps is below this (default 1e-3)",
        "window": "the steps that test looks at (default 3, at least 2)",
    },
    "maps": {
        "x": "the axis along the pictures' horizontal",
        "y": "the axis along their vertical",
        "panel": "a grid axis whose values get one panel each",
    },
    "basin": {
        "center": '"gait": offsets around the base scenario\'s settled gait, every walker starting with the '
                  'controller\'s states there; "initial": around its own initial state (default "gait")',
        "settle_steps": "steps walked from the base scenario to settle on the gait (default 40; center \"gait\")",
        "early_exit": "stop a walker once a pre-impact state enters the contraction ball of the base scenario's "
                      "periodic orbit (outcome reached_orbit, status converged: it walks on to the gait); only "
                      "initial-state offsets may vary (default false)",
    },
}
