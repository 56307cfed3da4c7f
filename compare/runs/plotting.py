"""The results' plot methods (``result.plot_step("elevator")``, ``result.plot_bode("q", "elevator")``):
the report layer's figure code, called, not copied.

The report layer draws (:mod:`rq4verify.compare.report`); this room sits below it and does not
import it. The figure functions are reached through the package's public names
(``rq4verify.time_comparison_figure``, ``rq4verify.bode_figure``), which load the report module
on first use, as a user's own call would.
"""

from __future__ import annotations

import numpy as np

import rq4verify

__all__ = ["figure_axes", "comparison_axes"]


def figure_axes(name: str, *args, **kwargs) -> np.ndarray:
    """The axes (an array, as ``plt.subplots``) of the report's figure ``rq4verify.<name>(*args)``."""
    fig = getattr(rq4verify, name)(*args, **kwargs)
    return np.array(fig.axes, dtype=object)


def comparison_axes(comparisons, surface: str, kind: str = "step") -> np.ndarray:
    """The axes of the report's time-comparison figure
    (:func:`rq4verify.compare.report.figures.time_comparison_figure`) of the ``kind`` (``step``,
    ``ramp``, ...) on ``surface`` among ``comparisons``
    (:class:`~rq4verify.compare.time.metrics.RunComparison`), one panel a channel."""
    for c in comparisons:
        if c.surface == surface and c.kind == kind:
            return figure_axes("time_comparison_figure", c)
    there = ", ".join(f"{c.surface} {c.kind}" for c in comparisons) or "none (no time-domain stage)"
    raise KeyError(f"no {surface} {kind} in this result; there are {there}")
