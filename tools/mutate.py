#!/usr/bin/env python3
"""Mutation check of the C++ test suite (issue 19 item 8). Python 3.11+ standard library only.

Each mutant in tools/mutants.toml is one exact textual replacement (file, old, new) that plants a
plausible single-point bug. For each mutant the script

  1. checks that `old` occurs exactly once in `file` (else the list is stale: an error),
  2. applies it to a copy of the source tree (build/mutate/src, synced from the working tree),
  3. rebuilds `activeseat_tests` incrementally in a persistent build directory inside the copy
     (build/mutate/src/build/cpp, laid out like build/cpp so that ccache hits the developer's
     objects), runs the C++ tests (the mutant's `filter`, or the full suite with --full),
  4. restores the file, and records killed (a test failed, or the run crashed or timed out),
     survived (every test passed) or invalid (the mutant does not compile).

Before the mutants, the unmutated copy is built and the same tests are run once: they must pass,
or a "kill" would mean nothing. The result is a table (name, area, result, killing tests, time);
the exit status is 0 only if every mutant was killed.

    python3 tools/mutate.py                 # every mutant, its own filter
    python3 tools/mutate.py --full          # every mutant against the whole C++ suite
    python3 tools/mutate.py --only end_stop_clearance --only end_stop_pulls
    python3 tools/mutate.py --list          # print the mutants and exit
    python3 tools/mutate.py --markdown      # the result table as Markdown (for TESTING.md)
"""

from __future__ import annotations

import argparse
import dataclasses
import filecmp
import os
import re
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SKIP_DIRS = {".git", "build", ".venv", "out", "__pycache__", ".pytest_cache", ".ruff_cache"}


@dataclasses.dataclass
class Mutant:
    name: str
    area: str
    file: str
    old: str
    new: str
    filter: str
    why: str


@dataclasses.dataclass
class Outcome:
    mutant: Mutant
    result: str  # killed, survived, invalid
    killers: list[str]
    seconds: float
    detail: str = ""


def load_mutants(path: Path) -> list[Mutant]:
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    out = []
    names = set()
    for i, m in enumerate(data.get("mutant", [])):
        missing = [k for k in ("name", "area", "file", "old", "new") if k not in m]
        if missing:
            sys.exit(f"{path}: mutant #{i + 1} lacks {', '.join(missing)}")
        if m["name"] in names:
            sys.exit(f"{path}: duplicate mutant name {m['name']!r}")
        if m["old"] == m["new"]:
            sys.exit(f"{path}: mutant {m['name']!r} does not change anything")
        names.add(m["name"])
        out.append(
            Mutant(
                m["name"],
                m["area"],
                m["file"],
                m["old"],
                m["new"],
                m.get("filter", "*"),
                m.get("why", ""),
            )
        )
    return out


def source_files() -> list[str]:
    """Tracked and untracked (not ignored) files of the working tree, relative to ROOT."""
    res = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    files = [f for f in res.stdout.decode().split("\0") if f]
    return [f for f in files if (ROOT / f).is_file()]


def sync_copy(src: Path) -> int:
    """Makes `src` hold the working tree's files; only changed files are rewritten (so ninja
    rebuilds only what changed). Returns the number of files written or removed."""
    wanted = set(source_files())
    changed = 0
    for rel in sorted(wanted):
        a, b = ROOT / rel, src / rel
        if b.is_file() and filecmp.cmp(a, b, shallow=False):
            continue
        b.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(a, b)
        changed += 1
    for dirpath, dirnames, filenames in os.walk(src):
        rel_dir = Path(dirpath).relative_to(src)
        if rel_dir == Path("."):
            dirnames[:] = [d for d in dirnames if d not in SKIP_DIRS]
        else:
            dirnames[:] = [d for d in dirnames if d not in {"__pycache__"}]
        for f in filenames:
            rel = (rel_dir / f).as_posix()
            if rel not in wanted:
                (src / rel).unlink()
                changed += 1
    return changed


def build_env() -> dict[str, str]:
    env = dict(os.environ)
    env.setdefault("CMAKE_CXX_COMPILER_LAUNCHER", "ccache")
    env.setdefault("CMAKE_C_COMPILER_LAUNCHER", "ccache")
    env.setdefault("CCACHE_BASEDIR", str(ROOT.parent if ROOT.parent != ROOT else ROOT))
    venv_bin = ROOT / ".venv" / "bin"
    if venv_bin.is_dir():
        env["PATH"] = f"{venv_bin}{os.pathsep}{env.get('PATH', '')}"
    return env


def configure(src: Path, build: Path, env: dict[str, str]) -> None:
    if (build / "build.ninja").is_file():
        return
    cmd = [
        "cmake",
        "-S",
        str(src),
        "-B",
        str(build),
        "-G",
        "Ninja",
        "-DCMAKE_BUILD_TYPE=Release",
        "-DACTIVESEAT_BUILD_PYTHON=OFF",
        "-DACTIVESEAT_BUILD_BENCH=OFF",
    ]
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)


def ninja(build: Path, jobs: int, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["ninja", "-C", str(build), f"-j{jobs}", "activeseat_tests"],
        env=env,
        capture_output=True,
        text=True,
    )


FAILED = re.compile(r"^\[  FAILED  \] (\S+)", re.M)


def run_tests(build: Path, gtest_filter: str, timeout: float) -> tuple[bool, list[str], str]:
    """Runs the test binary; returns (all passed, failing tests, note)."""
    cmd = [str(build / "activeseat_tests"), f"--gtest_filter={gtest_filter}", "--gtest_brief=1"]
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=build)
    except subprocess.TimeoutExpired:
        return False, [], f"timeout after {timeout:.0f} s"
    failed = sorted(set(FAILED.findall(res.stdout)))
    if res.returncode == 0:
        if "0 tests" in res.stdout and "[  PASSED  ] 0 tests" in res.stdout:
            return True, [], "filter matched no test"
        return True, [], ""
    note = "" if failed else f"exit status {res.returncode} (crash?)"
    return False, failed, note


def apply(src: Path, m: Mutant) -> tuple[Path, str]:
    path = src / m.file
    if not path.is_file():
        sys.exit(f"mutant {m.name}: no file {m.file}")
    text = path.read_text(encoding="utf-8")
    count = text.count(m.old)
    if count != 1:
        sys.exit(f"mutant {m.name}: old text occurs {count} times in {m.file} (must be exactly 1)")
    path.write_text(text.replace(m.old, m.new), encoding="utf-8")
    return path, text


def table(outcomes: list[Outcome], markdown: bool) -> str:
    rows = []
    for o in outcomes:
        killers = ", ".join(o.killers[:3]) + (
            f" (+{len(o.killers) - 3})" if len(o.killers) > 3 else ""
        )
        if not killers:
            killers = o.detail
        rows.append((o.mutant.name, o.mutant.area, o.result, killers, f"{o.seconds:.0f} s"))
    head = ("mutant", "area", "result", "killed by", "time")
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(r[:3]) + f" | {r[3]} | {r[4]} |" for r in rows]
        return "\n".join(lines)
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]
    widths[3] = min(widths[3], 70)
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    lines = [fmt.format(*head), fmt.format(*("-" * w for w in widths))]
    lines += [fmt.format(*(str(c)[:70] for c in r)) for r in rows]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mutants", type=Path, default=ROOT / "tools" / "mutants.toml")
    ap.add_argument("--only", action="append", default=[], help="run only this mutant (repeat)")
    ap.add_argument("--full", action="store_true", help="run the whole C++ suite per mutant")
    ap.add_argument("--jobs", type=int, default=2, help="ninja -j (default 2)")
    ap.add_argument("--timeout", type=float, default=600.0, help="per test run [s]")
    ap.add_argument("--work", type=Path, default=ROOT / "build" / "mutate")
    ap.add_argument("--list", action="store_true", help="print the mutants and exit")
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    args = ap.parse_args()

    mutants = load_mutants(args.mutants)
    if args.only:
        unknown = set(args.only) - {m.name for m in mutants}
        if unknown:
            sys.exit(f"unknown mutant(s): {', '.join(sorted(unknown))}")
        mutants = [m for m in mutants if m.name in args.only]
    if args.list:
        for m in mutants:
            print(f"{m.name:32} {m.area:10} {m.file}  [{m.filter}]\n    {m.why}")
        return 0

    src = args.work / "src"
    build = src / "build" / "cpp"
    env = build_env()
    t0 = time.monotonic()
    print(f"syncing {src} ...", flush=True)
    print(f"  {sync_copy(src)} files updated", flush=True)
    configure(src, build, env)
    # Every old text must be in place before anything is built.
    for m in mutants:
        text = (src / m.file).read_text(encoding="utf-8") if (src / m.file).is_file() else ""
        if text.count(m.old) != 1:
            sys.exit(f"mutant {m.name}: old text occurs {text.count(m.old)} times in {m.file}")

    print("building the unmutated tree ...", flush=True)
    res = ninja(build, args.jobs, env)
    if res.returncode != 0:
        print(res.stdout[-4000:], res.stderr[-4000:])
        sys.exit("the unmutated tree does not build")
    filters = ["*"] if args.full else sorted({m.filter for m in mutants})
    print("baseline: the selected tests must pass unmutated ...", flush=True)
    for f in filters:
        ok, failed, note = run_tests(build, f, args.timeout)
        if not ok:
            sys.exit(f"baseline fails for filter {f}: {failed} {note}")
    print(f"  baseline ok ({time.monotonic() - t0:.0f} s)", flush=True)

    outcomes = []
    for i, m in enumerate(mutants, 1):
        start = time.monotonic()
        path, original = apply(src, m)
        try:
            res = ninja(build, args.jobs, env)
            if res.returncode != 0:
                outcome = Outcome(m, "invalid", [], time.monotonic() - start, "does not compile")
            else:
                ok, failed, note = run_tests(build, "*" if args.full else m.filter, args.timeout)
                outcome = Outcome(
                    m, "survived" if ok else "killed", failed, time.monotonic() - start, note
                )
        finally:
            path.write_text(original, encoding="utf-8")
        outcomes.append(outcome)
        print(
            f"[{i}/{len(mutants)}] {m.name}: {outcome.result} ({outcome.seconds:.0f} s) "
            f"{', '.join(outcome.killers[:3]) or outcome.detail}",
            flush=True,
        )
    # Leave the build tree matching the unmutated sources.
    ninja(build, args.jobs, env)

    print()
    print(table(outcomes, args.markdown))
    killed = sum(o.result == "killed" for o in outcomes)
    print(
        f"\n{killed}/{len(outcomes)} killed, "
        f"{sum(o.result == 'survived' for o in outcomes)} survived, "
        f"{sum(o.result == 'invalid' for o in outcomes)} invalid; "
        f"{time.monotonic() - t0:.0f} s in all"
    )
    survivors = [o.mutant.name for o in outcomes if o.result != "killed"]
    if survivors:
        print("NOT KILLED: " + ", ".join(survivors))
    return 0 if not survivors else 1


if __name__ == "__main__":
    sys.exit(main())
