"""The colours and line styles every figure shares (the paper's, the training's, the episode renderer's)."""

OKABE_ITO = {"black": "#000000", "orange": "#E69F00", "sky": "#56B4E9", "green": "#009E73", "blue": "#0072B2",
             "vermillion": "#D55E00", "purple": "#CC79A7", "grey": "#7f7f7f"}
"""Okabe and Ito's colour-blind-safe palette (its yellow left out: too pale on white)."""

LINE_STYLES = ("-", "--", ":", "-.")
"""The line styles that tell apart the series of one colour (error rates, penalties), in the order they are used."""
