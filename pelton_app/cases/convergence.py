r"""Convergence study of a verification case: its error and run time over a series of dp.

The case runs at every spacing of its ``DP_SERIES`` (coarse to fine); the table lists dp,
particles, steps, error and wall-clock time, so it reads both as a convergence table and as an
error-against-run-time table. Two orders are reported:

* ``order``: the slope p of the least-squares fit :math:`\log e = p \log dp + c`
  (:func:`analysis.metrics.observed_order`), the order at which the error vanishes; it is the
  right measure when the reference is exact (``hydrostatic``);
* ``richardson_order`` and ``extrapolated_error``: from the three finest spacings
  (:func:`analysis.metrics.richardson_extrapolation`), the order at which the error itself
  settles and the error left at dp -> 0; the right measure against measurements (``dam-break``),
  whose error does not tend to zero. They are None when the three errors do not change
  monotonically.

References
----------
P. J. Roache (1998). Verification and Validation in Computational Science and Engineering.
Hermosa, Albuquerque, ch. 5.
"""

from dataclasses import dataclass, field

from pelton_app.cases import get_case
from pelton_app.cases.result import VerifyInputError

ROW_KEYS = ("dp", "particles", "steps", "error", "wall_s")
"""Columns of a convergence table."""


@dataclass
class ConvergenceStudy:
    """The runs of one case over a series of dp; build it with :meth:`plan`, fill it with :meth:`run`.

    Parameters
    ----------
    case : str
        Case name.
    dim : int
        Space dimension.
    walls : str
        Wall condition.
    device : str
        Warp device alias.
    dps : list of float
        Spacings [m], coarse to fine.
    results : list of VerifyResult
        One result per spacing run so far.
    """

    case: str
    dim: int
    walls: str
    device: str
    dps: list
    results: list = field(default_factory=list)

    @classmethod
    def plan(cls, case, dim=None, walls="adami", device="cpu", dps=None):
        """A validated, not yet run study of case ``case``.

        Parameters
        ----------
        case : str
            Case name (see :data:`pelton_app.cases.CASES`).
        dim : int, optional
            Space dimension (the case's default if None).
        walls : {"adami", "dbc"}, optional
            Wall condition.
        device : str, optional
            Warp device.
        dps : sequence of float, optional
            Spacings [m], coarse to fine; the case's ``DP_SERIES[dim]`` if None.

        Raises
        ------
        VerifyInputError
            For an unknown case, dim, wall condition or device, or fewer than two spacings.
        """
        from pelton_app.cases import tank

        module = get_case(case)
        dim = tank.check_dim(dim, module.DIMS)
        dps = list(module.DP_SERIES[dim] if dps is None else dps)
        if len(dps) < 2 or any(b >= a for a, b in zip(dps, dps[1:])):
            raise VerifyInputError(f"a convergence study needs at least two spacings from coarse to fine, got {dps}")
        return cls(case, dim, tank.check_walls(walls), tank.check_device(device), dps)

    @property
    def metric(self):
        """What the error of the case measures."""
        return get_case(self.case).METRIC

    @property
    def reference(self):
        """What the case compares with."""
        return get_case(self.case).REFERENCE

    def run(self, on_result=None):
        """Run the case at every spacing; return the study.

        Parameters
        ----------
        on_result : callable, optional
            Called with each :class:`~pelton_app.cases.result.VerifyResult` as soon as it is
            done (progress display).

        Raises
        ------
        VerifyInputError
            For a spacing the case cannot use (checked before anything runs).
        sph.HealthError
            If a run becomes unstable; ``results`` and ``on_result`` keep the runs before it.
        """
        from pelton_app.cases import tank

        module = get_case(self.case)
        for dp in self.dps:
            for extent, what in module.EXTENTS:
                tank.check_dp(dp, extent, what)
        for dp in self.dps:
            result = module.run(dp=dp, device=self.device, walls=self.walls, dim=self.dim)
            self.results.append(result)
            if on_result is not None:
                on_result(result)
        return self

    @property
    def rows(self):
        """The table: one dict of :data:`ROW_KEYS` per run."""
        return [row(r) for r in self.results]

    @property
    def order(self):
        """Least-squares order p of the error against dp [-], or None with fewer than two runs."""
        from analysis.metrics import observed_order

        if len(self.results) < 2:
            return None
        return observed_order([r.extras["dp"] for r in self.results], [r.error for r in self.results])

    @property
    def richardson(self):
        """(order, extrapolated error) from the three finest runs, or (None, None)."""
        from analysis.metrics import richardson_extrapolation

        last = self.results[-3:]
        try:
            return richardson_extrapolation([r.extras["dp"] for r in last], [r.error for r in last])
        except ValueError:
            return None, None

    def to_dict(self):
        """JSON-ready summary: case, settings, metric, reference, rows and orders."""
        p_r, limit = self.richardson
        return {
            "case": self.case,
            "dim": self.dim,
            "walls": self.walls,
            "device": self.device,
            "metric": self.metric,
            "reference": self.reference,
            "rows": self.rows,
            "order": self.order,
            "richardson_order": p_r,
            "extrapolated_error": limit,
        }

    def header(self):
        """The lines above the rows of the table: what ran where, the metric, column titles."""
        columns = f"{'dp [m]':>10} {'particles':>10} {'steps':>8} {'error [-]':>11} {'wall [s]':>9}"
        return f"{self.case}, {self.dim}D, walls {self.walls}, device {self.device}\n{self.metric}\n{columns}"

    def footer(self):
        """The line below the rows: the orders in words."""
        text = "observed order p = " + ("n/a" if self.order is None else f"{self.order:.2f}") + " (least-squares fit of log error on log dp)"
        p_r, limit = self.richardson
        if p_r is None:
            return text + "; Richardson: n/a (needs three monotone errors)"
        return text + f"; Richardson order {p_r:.2f}, error extrapolated to dp -> 0: {limit:.4e}"

    def table(self):
        """Plain-text table of the study."""
        return "\n".join([self.header(), *(row_line(r) for r in self.results), self.footer()])


def row(result):
    """The table row of one run: dp [m], particles, steps, error [-], wall_s [s]."""
    return dict(zip(ROW_KEYS, (result.extras["dp"], result.particles, result.steps, result.error, result.wall_s)))


def row_line(result):
    """One row of the text table."""
    r = row(result)
    return f"{r['dp']:>10.5g} {r['particles']:>10d} {r['steps']:>8d} {r['error']:>11.4e} {r['wall_s']:>9.1f}"


def study(case, dim=None, walls="adami", device="cpu", dps=None, on_result=None):
    """Plan and run a study in one call: ``ConvergenceStudy.plan(...).run(on_result)``."""
    return ConvergenceStudy.plan(case, dim, walls, device, dps).run(on_result)


__all__ = ["ConvergenceStudy", "row", "study"]
