"""Reports of a campaign: comfort fractions, distributions, worst cases and the summary.

Functions of the results DataFrame (one row per run): the fraction of stable runs meeting the
comfort targets per group, empirical CDFs per group, the worst runs, the text summary the CLI
prints and the ``summary.md`` / ECDF figure written next to the results.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from activeseat.campaign.storage import CampaignResult
from activeseat.campaign.study import Study


def comfort_fraction(df, targets: dict[str, float] | None = None, by: str = "controller"):
    """Per group: the fraction of runs that are stable and meet every target (SEAT below
    ``targets["seat"]``, A(8) below ``targets["a8_m_per_s2"]``), with the worst SEAT."""
    targets = targets or Study().targets
    ok = df["ok"] & df["stable"]
    for key, limit in targets.items():
        ok &= df[key] < limit
    g = df.assign(meets=ok).groupby(by)
    return g.agg(
        runs=("run_id", "size"),
        meets_targets=("meets", "mean"),
        stable=("stable", "mean"),
        seat_median=("seat", "median"),
        seat_worst=("seat", "max"),
        max_abs_x_worst_m=("max_abs_x_m", "max"),
        peak_force_worst_N=("peak_force_N", "max"),
    )


def plot_distributions(df, metric: str = "seat", by: str = "controller", ax=None):
    """Empirical CDF of ``metric`` per group (a population view), with axes and legend."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    for name, g in df.groupby(by):
        v = np.sort(g[metric].to_numpy())
        ax.step(v, np.arange(1, v.size + 1) / v.size, where="post", label=str(name))
    ax.set_xlabel(metric)
    ax.set_ylabel("fraction of runs ≤ value [-]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def worst_cases(df, metric: str = "seat", n: int = 5, by: str = "controller"):
    """The ``n`` runs with the largest ``metric`` per group."""
    return df.sort_values(metric, ascending=False).groupby(by).head(n)


def summarize(result: CampaignResult) -> str:
    """A short text summary (the CLI prints it)."""
    df = result.results
    lines = [
        f"study '{result.study.name}': {len(df)} runs ({result.ran} simulated now, "
        f"{result.skipped} resumed) on '{result.executor}' in {result.wall_s:.1f} s"
    ]
    if len(df) and "controller" in df:
        lines.append(comfort_fraction(df, result.study.targets).to_string())
    return "\n".join(lines)


def write_summary(result: CampaignResult, out: str | Path, metric: str = "seat") -> list[Path]:
    """Write ``summary.md`` (comfort fraction per controller and input, worst cases) and
    ``<metric>_ecdf.png`` (distribution per controller, one panel per excitation) to ``out``;
    return the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    df = result.results
    by = [k for k in ("controller", "excitation") if k in df]
    paths = []
    if not len(df) or not by:
        return paths
    table = comfort_fraction(df, result.study.targets, by=by)
    worst = worst_cases(df, "max_abs_x_m", n=3, by=by[0])
    text = [
        f"# Campaign '{result.study.name}'",
        "",
        f"{len(df)} runs; targets: "
        + ", ".join(f"{k} < {v:g}" for k, v in result.study.targets.items())
        + " (and stable).",
        "",
        table.to_markdown() if _has_tabulate() else "```\n" + table.to_string() + "\n```",
        "",
        "Largest stroke per controller:",
        "",
        "```\n" + worst.drop(columns=["message"], errors="ignore").to_string() + "\n```",
        "",
        f"![{metric}]({metric}_ecdf.png)",
        "",
    ]
    paths.append(out / "summary.md")
    paths[-1].write_text("\n".join(text))
    # One panel per excitation (each input is its own population), sharing the metric axis.
    groups = list(df.groupby("excitation")) if "excitation" in df else [("all inputs", df)]
    fig, axes = plt.subplots(
        len(groups), 1, figsize=(7, 2.8 * len(groups) + 0.6), sharex=True, squeeze=False
    )
    for ax, (excitation, g) in zip(axes[:, 0], groups, strict=True):
        plot_distributions(g, metric, by=by[0], ax=ax)
        if metric in result.study.targets:
            ax.axvline(result.study.targets[metric], color="k", ls="--", lw=0.8, label="target")
            ax.legend(fontsize=8)
        ax.set_title(f"{excitation}: {len(g)} runs")
        ax.set_xlabel("")
    axes[-1, 0].set_xlabel(metric)
    fig.suptitle(f"{result.study.name}: {metric} over {len(df)} runs, by input")
    fig.tight_layout()
    paths.append(out / f"{metric}_ecdf.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    return paths


def _has_tabulate() -> bool:
    try:
        import tabulate  # noqa: F401
    except ImportError:
        return False
    return True
