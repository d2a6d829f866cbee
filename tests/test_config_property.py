"""Any value of any config key (issue 15): ``eadfa simulate --set KEY=VALUE`` on a 5 x 3 m map ends
with exit 0 (reached), 3 (not reached) or 2 (refused, one line), never 1 (a bug) and never past a
time limit. Keys are every leaf of the Scenario model; values are valid ones near the default and
invalid ones of every kind (wrong type, sign, zero, tiny, huge, non-finite, nested).

A handful of examples in the default suite; ``--hypothesis-profile=thorough`` runs many more.
Messages of the refusals are one line, checked here as in the corpus.
"""

from __future__ import annotations

import typing

from bad_input_corpus import OK_TXT, TINY, run_inprocess, write_files
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import BaseModel

LIMIT_S = 60.0


def leaf_keys(model: type[BaseModel], prefix: str = "") -> list[tuple[str, object]]:
    """(dotted key, default) of every leaf field of ``model`` (nested models walked)."""
    out = []
    for name, f in model.model_fields.items():
        ann = f.annotation
        inner = [a for a in typing.get_args(ann) if isinstance(a, type)] or [ann]
        sub = next((a for a in inner if isinstance(a, type) and issubclass(a, BaseModel)), None)
        if sub is not None and typing.get_origin(ann) is not list:
            out += leaf_keys(sub, f"{prefix}{name}.")
        else:
            default = None if f.default_factory is not None else f.default
            out.append((f"{prefix}{name}", default))
    return out


def _keys():
    from eadfa_cli.config import Scenario

    return [(k, d) for k, d in leaf_keys(Scenario) if k not in ("map.file", "plugins.modules", "start", "goal")]


KEYS = _keys()
WEIRD = ["-1", "0", "1e-300", "1e308", "-1e308", "nan", "inf", "-inf", "true", '"text"', "[]", "[1, 2]",
         "{a = 1}", '""', "[[1e308, 0], [0, 1]]", "18446744073709551616", "0.5"]


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    return repr(v)


@st.composite
def override(draw):
    key, default = draw(st.sampled_from(KEYS))
    if isinstance(default, (int, float)) and not isinstance(default, bool) and draw(st.booleans()):
        value = toml_value(type(default)(draw(st.floats(0.25, 4.0)) * (default or 1)))  # near the default
    else:
        value = draw(st.sampled_from(WEIRD))
    return f"{key}={value}"


@settings(max_examples=max(3, settings().max_examples // 12), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(items=st.lists(override(), min_size=1, max_size=3))
def test_any_override_is_exit_0_2_or_3_in_bounded_time(tmp_path_factory, items):
    folder = tmp_path_factory.mktemp("prop")
    write_files(folder, {"m.txt": OK_TXT, "tiny.toml": TINY})
    argv = ["simulate", "tiny.toml", "-q", "--json", "--set", "sim.max_time=5"]
    for item in items:
        argv += ["--set", item]
    r = run_inprocess(argv, folder, timeout=LIMIT_S)
    assert "Traceback" not in r.stderr, r.stderr
    assert r.returncode in (0, 2, 3), (items, r.returncode, r.stderr)
    if r.returncode == 2:
        lines = r.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("eadfa: error: ") and "internal" not in lines[0], r.stderr


def test_the_property_sees_every_table():
    tables = {k.split(".")[0] for k, _ in KEYS}
    assert {"robot", "local_planner", "sim", "map", "global_planner"} <= tables
    assert len(KEYS) > 60
