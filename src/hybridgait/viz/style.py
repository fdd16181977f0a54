"""Colours and sizes shared by the animation, the strip and the HTML player (which receives
them as data), so that all three look alike."""

LEG_COLORS = ("#1f5fa8", "#e07b00")   # the two physical legs: blue, orange
TORSO_COLOR = "#3a3a3a"
LEG_MASS_COLOR = "#222222"
BODY_MASS_COLOR = "#c0182a"            # the hip's and the bodies' masses
MASS_COLORS = {False: LEG_MASS_COLOR, True: BODY_MASS_COLOR}
GROUND_FACE = "#efe4d0"
GROUND_EDGE = "#8a6d3b"
SURFACE_COLOR = "#5b4320"
IMPACT_COLOR = "#d62728"
HIP_TRACE_COLOR = "#9aa7b8"


def as_dict():
    return {"legs": list(LEG_COLORS), "torso": TORSO_COLOR, "bodyMass": BODY_MASS_COLOR,
            "legMass": LEG_MASS_COLOR, "groundFace": GROUND_FACE,
            "groundEdge": GROUND_EDGE, "surface": SURFACE_COLOR, "impact": IMPACT_COLOR,
            "hipTrace": HIP_TRACE_COLOR}
