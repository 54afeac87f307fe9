"""The tree study's Gaussian football trees: the trees its tuned settings were found on."""

import importlib.util
from pathlib import Path

from hierac.tree import load_tree

STUDY = Path(__file__).resolve().parent.parent / "examples" / "tree_study.py"


def _study():
    spec = importlib.util.spec_from_file_location("tree_study", STUDY)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_gaussian_angles_keeps_every_periodic_parameter_a_gaussian_at_any_depth():
    study = _study()
    tree = load_tree(study.gaussian_angles("football_3level"))
    shipped = load_tree("football_3level")
    assert [n.path for n in tree.nodes] == [n.path for n in shipped.nodes]
    angles = [(n.path, n.node.periodic, n.node.not_periodic) for n in tree.nodes if n.kind == "continuous"]
    assert angles == [(path, (), ("direction",)) for path in
                      ("root.options.move.options.dash", "root.options.move.options.turn",
                       "root.options.ball.options.kick")]  # fmt: skip
    assert all(n.node.periodic == ("direction",) for n in shipped.nodes if n.kind == "continuous")
    product = {"name": "car", "root": {"kind": "product", "children": {
        "steer": {"kind": "continuous", "params": {"angle": [-180.0, 180.0]}, "periodic": ["angle"]},
        "gear": {"kind": "discrete", "options": {"low": None, "high": None}}}}}  # fmt: skip
    assert load_tree(study.gaussian_angles(product)).nodes[1].node.not_periodic == ("angle",)


def test_the_study_trains_the_gaussian_football_trees_with_its_own_settings():
    study = _study()
    for name in ("football_3level", "half_field_football", "football_3level_conditioned"):
        run = study.RUNS[name]
        assert all(n.node.not_periodic == ("direction",) for n in run.load_tree().nodes if n.kind == "continuous")
        assert run.hppo["hidden_sizes"] == (64, 64) and run.hppo["learning_rate"] == 1e-3
    assert study.RUNS["football_3level_conditioned"].load_tree().conditioning == "parent"
