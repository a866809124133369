"""The documented athletes: inside the model's domain and the human ranges, every number sourced and documented."""

import ast
import inspect
import math
import pathlib
import warnings

import pytest

import polevault as pv
from polevault.athlete import reality, vaulter
from polevault.model.parameters import SPACE
from polevault.model.takeoff import SEARCH_RANGE

DOCS = pathlib.Path(__file__).resolve().parents[1] / "docs" / "vaulters.md"


@pytest.mark.parametrize("name", pv.Vaulter.presets())
def test_preset_lies_in_the_model_domain_and_the_human_ranges(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # a preset never warns, nor does its solved pole
        v = pv.Vaulter.preset(name)
        done = v.solve()
    assert v.unknown == "stiffness" and done.unknown is None
    for field in ("mass", "pole_length", "speed", "plant_angle"):
        lo, hi = vaulter.HUMAN_RANGE[field]
        assert lo < getattr(v, field) < hi, field
    lo, hi = vaulter.HUMAN_RANGE["stiffness"]
    assert lo < done.stiffness < hi
    # the nondimensional vault: inside the nominal domain and strictly inside the ranges the takeoff solvers search
    for nd in ("eps", "vartheta0", "theta0"):
        x = getattr(done, nd)
        assert SPACE[nd].in_nominal(x), (nd, x)
        if nd in SEARCH_RANGE:
            lo, hi = SEARCH_RANGE[nd]
            assert lo < x < hi, (nd, x)
    # eps and vartheta0 follow from the SI numbers by their definitions (independent of the class's properties)
    assert done.eps == pytest.approx(v.mass * v.g / (done.stiffness * v.pole_length), rel=1e-14)
    assert done.vartheta0 == pytest.approx(v.speed / (v.pole_length * math.sqrt(done.stiffness / v.mass)), rel=1e-14)


def _preset_field_comments() -> dict:
    """{(preset, field): the comment lines just above the field in vaulter.py}."""
    lines, start = inspect.getsourcelines(vaulter)
    source = "".join(lines)
    tree = ast.parse(source)
    node = next(n for n in tree.body if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == "PRESETS")
    text = source.splitlines()
    found = {}
    for key, call in zip(node.value.keys, node.value.values):
        for kw in call.keywords:
            comment, i = [], kw.value.lineno - 2
            while i >= 0 and text[i].strip().startswith("#"):
                comment.insert(0, text[i].strip())
                i -= 1
            found[(key.value, kw.arg)] = " ".join(comment)
    return found


def test_every_preset_number_says_where_it_comes_from():
    comments = _preset_field_comments()
    assert {p for p, _ in comments} == set(vaulter.PRESETS)
    for (preset, field), comment in comments.items():
        if vaulter.PRESETS[preset][field] is None:
            continue
        assert any(word in comment for word in ("measured", "derived", "estimate")), (preset, field, comment)


def test_preset_numbers_are_the_documented_ones():
    text = DOCS.read_text()
    for name, fields in vaulter.PRESETS.items():
        section = text[text.index(f"### `{name}`") :]
        section = section[: section.find("\n### ", 1) if "\n### " in section[1:] else len(section)]
        assert f"| mass | {fields['mass']:g} kg |" in section, name
        assert f"| grip (pole_length) | {fields['pole_length']:g} m |" in section, name
        assert f"| run-up speed | {fields['speed']:g} m/s |" in section, name
        assert f"| plant angle | {math.degrees(fields['plant_angle']):.1f} deg |" in section, name


def test_the_world_record_is_the_newest_one_found():
    # Duplantis cleared 6.31 m in Uppsala on 12 March 2026 (his 15th world record; 6.30 m, Tokyo, 15 September 2025
    # before it); the women's record is still Isinbayeva's 5.06 m (Zurich, 2009)
    assert reality.WORLD_RECORD["height_m"] == 6.31 and reality.WORLD_RECORD["year"] == 2026
    assert reality.WORLD_RECORD["date"] == "2026-03-12"
    assert reality.WORLD_RECORD_WOMEN["height_m"] == 5.06 and reality.WORLD_RECORD_WOMEN["year"] == 2009
    text = reality.report(reality.reality("club-men", speeds=(8.0, 8.4)))
    assert "6.31 m" in text and "2026" in text
