"""The result of an identification fit (:func:`activeseat.identify.fit_component`,
:func:`activeseat.identify.fit_plant`): values, standard errors, residual diagnostics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from activeseat import _core

FitStatus = _core.FitStatus


@dataclass
class FitResult:
    """Outcome of :func:`fit_component` or :func:`fit_plant` (the C++ FitResult).

    ``params`` maps every parameter name to its value, ``std_errors`` to its standard error (0
    for fixed ones, NaN when not identifiable; classic or sandwich, ``stats["std_error_method"]``)
    and ``classic_std_errors`` to σ̂·√diag((JᵀJ)⁻¹); ``correlation`` is over ``free_names``.
    ``status`` starts at ``not_run``; "not identifiable" and solver failures are statuses with a
    ``message``, not exceptions.

    Residual diagnostics in ``stats``: ``residual_std`` (σ̂), ``durbin_watson``,
    ``residual_lag1`` and ``residuals_autocorrelated`` (|lag-1| > 0.5: the classic standard
    errors are too small, see :func:`activeseat.identify.fit_plant`'s ``std_errors``).
    ``solver_log`` holds the Ceres lines of the fit (also sent to the ``activeseat.identify``
    logger), ``stats["failed_starts"]`` counts the starts that failed.
    """

    status: Any
    message: str
    model: str
    params: dict[str, float]
    std_errors: dict[str, float]
    fixed: dict[str, bool]
    free_names: list[str]
    covariance: np.ndarray
    correlation: np.ndarray
    unidentifiable: list[str]
    stats: dict[str, float] = field(default_factory=dict)
    raw: Any = None
    classic_std_errors: dict[str, float] = field(default_factory=dict)
    solver_log: list[str] = field(default_factory=list)

    @classmethod
    def _from_core(cls, r) -> FitResult:
        stats = {
            "cost": r.cost,
            "residual_std": r.residual_std,
            "fit_nrmse": r.fit_nrmse,
            "fit_r2": r.fit_r2,
            "validation_nrmse": r.validation_nrmse,
            "validation_r2": r.validation_r2,
            "jacobian_rcond": r.jacobian_rcond,
            "num_residuals": r.num_residuals,
            "iterations": r.iterations,
            "total_iterations": r.total_iterations,
            "num_starts": r.num_starts,
            "best_start": r.best_start,
            "wall_time_s": r.wall_time_s,
            "durbin_watson": r.durbin_watson,
            "residual_lag1": r.residual_lag1,
            "residuals_autocorrelated": bool(r.residuals_autocorrelated),
            "std_error_method": r.std_error_method,
            "hac_lag": r.hac_lag,
            "failed_starts": r.failed_starts,
        }
        return cls(
            status=r.status,
            message=r.message,
            model=r.model,
            params=dict(zip(r.names, r.values, strict=True)),
            std_errors=dict(zip(r.names, r.std_errors, strict=True)),
            fixed=dict(zip(r.names, r.fixed, strict=True)),
            free_names=list(r.free_names),
            covariance=np.asarray(r.covariance),
            correlation=np.asarray(r.correlation),
            unidentifiable=list(r.unidentifiable),
            stats=stats,
            raw=r,
            classic_std_errors=dict(zip(r.names, r.classic_std_errors, strict=True)),
            solver_log=list(r.solver_log),
        )

    @property
    def ok(self) -> bool:
        """True if the fit converged with full-rank Jacobian."""
        return self.status == FitStatus.converged

    def __getattr__(self, name: str):
        stats = self.__dict__.get("stats", {})
        if name in stats:
            return stats[name]
        raise AttributeError(f"FitResult has no attribute '{name}'")

    def to_frame(self):
        """A DataFrame: value, std_error, relative std error [%] and fixed, per parameter."""
        import pandas as pd

        rows = []
        for name, value in self.params.items():
            se = self.std_errors[name]
            rel = 100.0 * se / abs(value) if value and math.isfinite(se) else math.nan
            rows.append((name, value, se, rel, self.fixed[name]))
        return pd.DataFrame(
            rows, columns=["parameter", "value", "std_error", "rel_std_error_pct", "fixed"]
        ).set_index("parameter")

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable summary: status, message, model, per-parameter value, standard
        error and fixed flag, the free names with their correlation matrix, and the statistics
        (NaN written as None)."""

        def num(v):
            v = float(v)
            return v if math.isfinite(v) else None

        return {
            "status": self.status.name,
            "message": self.message,
            "model": self.model,
            "parameters": {
                n: {
                    "value": num(v),
                    "std_error": num(self.std_errors[n]),
                    "fixed": bool(self.fixed[n]),
                }
                for n, v in self.params.items()
            },
            "free_names": list(self.free_names),
            "correlation": [[num(c) for c in row] for row in np.atleast_2d(self.correlation)]
            if self.correlation.size
            else [],
            "unidentifiable": list(self.unidentifiable),
            "stats": {
                k: (num(v) if isinstance(v, float) else v)
                for k, v in self.stats.items()
                if isinstance(v, int | float | bool | str)
            },
        }

    def report(self) -> str:
        """A plain-text report table (status, parameters with standard errors, fit quality)."""
        lines = [
            f"model {self.model}: {self.status.name} — {self.message}",
            f"{'parameter':<16}{'value':>14}{'std error':>14}{'rel %':>9}",
        ]
        for name, row in self.to_frame().iterrows():
            tag = "  (fixed)" if row["fixed"] else ""
            lines.append(
                f"{name:<16}{row['value']:>14.6g}{row['std_error']:>14.3g}"
                f"{row['rel_std_error_pct']:>9.3g}{tag}"
            )
        s = self.stats
        lines.append(
            f"fit: NRMSE {s['fit_nrmse']:.4g}, R² {s['fit_r2']:.6f}, σ̂ {s['residual_std']:.4g}, "
            f"cost {s['cost']:.6g}, N {s['num_residuals']}"
        )
        if math.isfinite(s["validation_nrmse"]):
            lines.append(
                f"validation: NRMSE {s['validation_nrmse']:.4g}, R² {s['validation_r2']:.6f}"
            )
        lines.append(
            f"residuals: Durbin–Watson {s['durbin_watson']:.3g}, lag-1 autocorrelation "
            f"{s['residual_lag1']:.3g}"
            + (" (strongly autocorrelated)" if s["residuals_autocorrelated"] else "")
            + f"; standard errors: {s['std_error_method']}"
        )
        lines.append(
            f"{s['iterations']} iterations (best of {s['num_starts']} starts, start "
            f"{s['best_start']}), Jacobian rcond {s['jacobian_rcond']:.3g}, "
            f"{s['wall_time_s']:.3f} s"
        )
        return "\n".join(lines)
