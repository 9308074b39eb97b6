"""Malformed case files and `--set` values never escape `mpsimplicit check` as a
traceback (property test; needs hypothesis, the test extra's). The checker it uses is
tests/casecheck.py, whose deterministic cases are in tests/test_usability.py."""
import pytest
from casecheck import assert_one_error_line, check

hypothesis = pytest.importorskip("hypothesis")
st = hypothesis.strategies

_KEYS = ["l0", "t_end", "cfl", "source", "pressure", "weight", "body_force", "dim",
         "column_width", "water_depth", "tank_height", "pressure_probes", "level_gauges",
         "re_density", "beta", "cg_maxiter", "bogus", "case", "dt", "probe_radius",
         "front_gauge", ""]
_VALUES = st.one_of(
    st.sampled_from([0.02, 0.05, -1.0, 0.0, 1e-12, 1e30, 2, 3, 7, "x", "implicit",
                     "koshizuka", "1e-3", True, [0.0, -9.81], [], [[0.1, 0.1]], [1, 2, 3],
                     {"a": 1}, float("nan")]),
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
    st.text(max_size=8), st.lists(st.floats(-1, 1), max_size=4))
_SECTIONS = st.sampled_from(["", "geometry", "time", "probes", "pressure", "nonsense"])


def _toml_literal(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, float):
        return "nan" if v != v else ("inf" if v == float("inf") else
                                     "-inf" if v == float("-inf") else repr(v))
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_literal(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(_toml_literal(x) for x in v) + "]"
    return str(v)


@hypothesis.settings(max_examples=250, deadline=None,
                     suppress_health_check=list(hypothesis.HealthCheck))
@hypothesis.given(case=st.sampled_from(["dam-break", "hydrostatic", "poiseuille", "nope"]),
                  entries=st.lists(st.tuples(_SECTIONS, st.sampled_from(_KEYS), _VALUES),
                                   max_size=5),
                  garbage=st.one_of(st.just(""), st.text(max_size=20)),
                  sets=st.lists(st.tuples(st.sampled_from(_KEYS), st.text(max_size=10)),
                                max_size=2))
def test_malformed_input_never_escapes(tmp_path_factory, case, entries, garbage, sets):
    """No traceback ever escapes `mpsimplicit check`: every failure is exit status 2 with
    one `mpsimplicit: error:` line naming what is wrong."""
    lines = [f'case = "{case}"']
    by_section = {}
    for sec, key, value in entries:
        by_section.setdefault(sec, []).append(f"{key} = {_toml_literal(value)}")
    lines += by_section.pop("", [])
    for sec, items in by_section.items():
        lines += [f"[{sec}]"] + items
    lines.append(garbage)
    path = tmp_path_factory.mktemp("h") / "case.toml"
    path.write_text("\n".join(lines), encoding="utf-8")
    # max_particles keeps an accidentally valid build small
    code, err = check(path, sets + [("max_particles", "20000")])
    assert code in (0, 2)
    if code == 2:
        assert_one_error_line(err)
