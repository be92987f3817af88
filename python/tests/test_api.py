"""The package's surface: the stubs name what the module has, the embedded 3D family."""

import ast
import pathlib

import numpy as np
import pytest

import strider
from strider import _strider

STUB = pathlib.Path(strider.__file__).with_name("_strider.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return names, tree


def test_stubs_cover_the_module():
    names, tree = stub_names()
    module = {n for n in dir(_strider) if not n.startswith("__")}
    assert module - names == set(), f"missing from the stubs: {module - names}"
    assert {n for n in names if n[0].isupper() or not n.startswith("_")} - module - {"ArrayLike", "F64", "C128"} == set()
    # Every stubbed class's public methods exist on the real class.
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            cls = getattr(_strider, node.name)
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not item.name.startswith("__"):
                    assert hasattr(cls, item.name), f"{node.name}.{item.name}"


def test_docstrings_state_units_and_conventions():
    assert "phi_hip > 0" in strider.SimpleWalker.__doc__
    assert "quaternion" in strider.Biped.__doc__
    for f in (strider.walk, strider.region, strider.SimpleWalker.stride, strider.Simulation.advance):
        assert f.__doc__ and len(f.__doc__) > 200


def test_embedded_gait_family():
    fam = strider.gait_family()
    levels = fam["summary"]["levels"]
    assert levels[0]["kp"] > levels[-1]["kp"] == 0.0
    for row, g in zip(levels, fam["gaits"]):
        assert row["closed_loop_radius"] < 1.0
        assert abs(np.max(np.abs(g["closed_loop"])) - row["closed_loop_radius"]) < 1e-12
        A, B, K = g["A"], g["B"], g["K"]
        assert A.shape[0] == A.shape[1] == B.shape[0] and K.shape == (B.shape[1], A.shape[0])
    # Without the aligner the open-loop gait is unstable (thesis: 3D needs foot placement).
    assert levels[-1]["open_loop_radius"] > 1.0


def test_compute_a_one_level_gait_family_and_walk_with_it(tmp_path):
    # One level (the thesis' 3D aligner, stable with fixed splays), one decision a step:
    # the periodic gait, its step-to-step LQR, written where the walk reads it.
    seen = []
    out = tmp_path / "family.json"
    spec = {"levels": [{"kp": 100.0, "kd": 13.0}], "pieces": 1, "rtol": 1e-6}
    summary = strider.compute_gait_family(spec, out=out, progress=lambda kind, kp: seen.append((kind, kp)))
    assert seen == [("gait", 100.0)]
    (level,) = summary["levels"]
    assert level["residual"] < 1e-6 and level["closed_loop_radius"] < 1.0
    assert strider.gait_family(out)["summary"] == summary
    walk = strider.biped_walk(mode="3d", controller="lqr", family=out, steps=3)
    assert walk.fall is None and walk.summary["start"] == "gait" and walk.summary["decisions"] == 3
    with pytest.raises(strider.InvalidInput, match="pieces"):
        strider.compute_gait_family({"pieces": 0})
