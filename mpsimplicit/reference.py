"""The parameter reference page: ``python -m mpsimplicit.reference > docs/parameters.md``."""
from __future__ import annotations

from .cases import CASES
from .options import SOLVER


def _rows(params):
    out = ["| name | default | unit | meaning | allowed |", "|---|---|---|---|---|"]
    for p in params:
        out.append(f"| `{p.name}` | `{p.default}` | {p.unit} | {p.meaning} | {p.allowed()} |")
    return out


def markdown() -> str:
    """The reference table of every parameter: the solver's, then each case's."""
    lines = ["# Parameters", "",
             "Generated from the parameter declarations of the solver's modules "
             "(`mpsimplicit/options.py` gathers them) and the case modules, by `python -m "
             "mpsimplicit.reference > docs/parameters.md`; set them with `--set key=value`, "
             "in a case file, or as keyword arguments of `mpsimplicit.run`. Radii are "
             "multiples of `l0`.", "", "## Solver (every case)", ""]
    lines += _rows(SOLVER)
    for name, mod in sorted(CASES.items()):
        lines += ["", f"## Case `{name}`", "", mod.__doc__.strip().splitlines()[0], ""]
        lines += _rows(mod.PARAMETERS)
        if mod.DEFAULTS:
            lines += ["", "Changed solver defaults: " + ", ".join(
                f"`{k} = {v:g}`" if isinstance(v, float) else f"`{k} = {v}`"
                for k, v in mod.DEFAULTS.items())]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
