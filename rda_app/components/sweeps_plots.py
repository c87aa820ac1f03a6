"""The Sweeps page's figures: the distribution of a metric and the failure rate, as chunks arrive.

:class:`SweepPlots` keeps the values received so far (one session's) and redraws both
figures from them: a histogram of the chosen metric (non-finite values, e.g. a response
that never settles, are counted beside it), and the failure rate against the number of
samples judged, with its exact 95 % confidence band
(:func:`rda_core.robustness.failure_rate`).  The ColumnDataSources are named
``"rda-sweeps-histogram"`` and ``"rda-sweeps-failure"`` (for tests).
"""

import numpy as np
from bokeh.models import ColumnDataSource
from bokeh.plotting import figure

from rda_app.components import sweeps_model as sm

HISTOGRAM, FAILURE = "rda-sweeps-histogram", "rda-sweeps-failure"
BINS = 30


def _figure(title, x_label, y_label):
    fig = figure(title=title, height=300, sizing_mode="stretch_width", tools="pan,wheel_zoom,box_zoom,reset,save",
                 toolbar_location="above")
    fig.xaxis.axis_label, fig.yaxis.axis_label = x_label, y_label
    return fig


class SweepPlots:
    """Both figures of one session, and the values they show."""

    def __init__(self):
        self.hist = ColumnDataSource({"left": [], "right": [], "count": []}, name=HISTOGRAM)
        self.rate = ColumnDataSource({"n": [], "rate": [], "low": [], "high": []}, name=FAILURE)
        self.histogram = _figure("Distribution of the metric", "metric", "samples")
        self.histogram.quad(left="left", right="right", bottom=0, top="count", source=self.hist,
                            fill_color="#1f77b4", line_color="white", fill_alpha=0.8)
        self.failure = _figure("Failure rate as samples arrive (95 % confidence band)", "samples judged",
                               "failure rate [%]")
        self.failure.varea(x="n", y1="low", y2="high", source=self.rate, fill_color="#d62728", fill_alpha=0.2,
                           legend_label="95 % interval (exact)")
        self.failure.line(x="n", y="rate", source=self.rate, color="#d62728", line_width=2,
                          legend_label="failure rate")
        self.failure.legend.location = "top_right"
        self.reset("metric")

    def reset(self, label):
        """Start a new sweep whose metric is ``label``; the figures keep the last sweep's data until
        its first chunk arrives (empty sources would leave Bokeh without ranges)."""
        self.values, self.failed, self.n, self.chunks = [], 0, 0, 0
        self.label = label

    @property
    def shown(self):
        """The figures have data (they are laid out once the first chunk arrived)."""
        return len(self.rate.data["n"]) > 0

    def add(self, part):
        """One chunk's part (:func:`rda_app.components.sweeps_model.sweep_job`): redraw both figures."""
        self.values.append(np.asarray(part["values"], dtype=float))
        passed = np.asarray(part["passed"], dtype=bool)
        self.failed += int(np.sum(~passed))
        self.n += len(passed)
        self.chunks += 1
        rate, low, high = sm.failure_summary(self.failed, self.n)
        point = {"n": [self.n], "rate": [100 * rate], "low": [100 * low], "high": [100 * high]}
        if self.chunks == 1:
            self.rate.data = point
            self.histogram.xaxis.axis_label = self.label
            self.histogram.title.text = f"Distribution of {self.label}"
        else:
            self.rate.stream(point)
        values = np.concatenate(self.values)
        finite = values[np.isfinite(values)]
        if finite.size:
            counts, edges = np.histogram(finite, bins=BINS if np.ptp(finite) > 0 else 1)
            self.hist.data = {"left": edges[:-1], "right": edges[1:], "count": counts}

    @property
    def non_finite(self):
        """How many values received so far are not finite (e.g. never settled within the run)."""
        return int(sum(np.sum(~np.isfinite(v)) for v in self.values))
