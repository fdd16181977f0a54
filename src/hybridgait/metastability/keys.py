"""The metastability file's tables and keys, each with what it means: ``spec.load_metastability``
accepts exactly these (any other is refused), and its reference page is generated from them. A
table's keys are ``KEYS[table]``; ``""`` is the file's top level.
"""

#: what each table is for
TABLES = {
    "": "the study itself",
    "set": "scenario keys set for the study: any scenario key = a value",
    "terrain": "the rough ground: from each footfall a ray whose slope (or level) is drawn i.i.d., one "
               "distribution per roughness",
    "monte_carlo": "walkers on rough ground until they fall or reach the cap",
    "markov": "the Markov chain over a mesh of the post-impact states around the gait",
}

KEYS = {
    "": {
        "name": "the study's name (default: the file's name)",
        "description": "one line on what it measures",
        "scenario": "the walker: a built-in scenario or a scenario file (relative to this file) on a plane "
                    "(terrain.kind = \"slope\"), whose walk settles on the gait that the walkers start from",
    },
    "set": {},
    "terrain": {
        "frame": '"base" (default: the walker measures its angles from the base plane\'s normal, as the terrain\'s '
                 'random kind walks it) or "ground" (from the normal of the ray it walks on, gravity\'s tilt that '
                 'ray\'s slope: the paper\'s walker, and any whose gait.guard is "switch")',
        "vary": '"slope" (default: the ray\'s inclination is drawn) or "height" (a level ray at a drawn offset)',
        "distribution": '"normal" (default) or "uniform"',
        "mean_deg": "vary = slope: the mean slope of the ground between footfalls, deg, positive uphill "
                    "(default: the scenario's plane)",
        "mean_m": "vary = height: the mean height offset of each footfall's ray, m (default 0)",
        "roughness_deg": "vary = slope: the roughness values, deg: the normal's standard deviation or the "
                         "uniform's half-width (required)",
        "roughness_m": "vary = height: the roughness values, m (required)",
    },
    "monte_carlo": {
        "walkers": "walkers per roughness (default 1000)",
        "max_steps": "the cap: a walker still walking after this many steps is censored (default 1000)",
        "seed": "the first walker's terrain seed; walker i walks seed + i (default 1)",
        "confidence": "the confidence of the intervals (default 0.95)",
    },
    "markov": {
        "samples": "terrain values each mesh point is stepped on (default 41; odd, so that the mean is one)",
        "span": "a normal's values cover the mean +- span standard deviations, the tails lumped into the end "
                "values (default 6)",
        "radius": "the mesh's spacing: a post-impact state farther than this from every mesh point, in units of "
                  "each coordinate's spread over a pilot walk, becomes a new point (default 0.25)",
        "variance": "distances are measured along the pilot walk's principal directions that hold this fraction "
                    "of its spread (default 0.995; 1: all)",
        "max_points": "the mesh's size at most (default 4000); states beyond it go to their nearest point",
    },
}
