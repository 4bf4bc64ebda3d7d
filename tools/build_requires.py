"""Prints the [build-system].requires of pyproject.toml, space-separated (none contains a space)."""

import tomllib
from pathlib import Path

data = tomllib.loads((Path(__file__).resolve().parent.parent / "pyproject.toml").read_text())
print(" ".join(data["build-system"]["requires"]))
