"""Scenarios from files, dicts and the built-in paper scenario; errors as ValueError naming the
field (the library's own reader: the same checks and messages as a scenario file)."""
import math
import os

import numpy as np
import pytest

import cotrans


def test_paper_scenario_is_the_shipped_file(source_dir):
    built_in = cotrans.paper_scenario()
    from_file = cotrans.load_scenario(os.path.join(source_dir, "scenarios", "paper.yaml"))
    assert built_in.to_yaml() == from_file.to_yaml()
    assert built_in.name == "paper"
    assert built_in.num_agents == 3
    assert built_in.dt == pytest.approx(0.1)
    assert built_in.duration == pytest.approx(60.0)
    assert built_in.task_components == ["x", "y", "z", "phi"]
    # the paper's goal x_O = [5, -(1.5 + sqrt(2)/2), 0.2 + sqrt(2)/2, pi/2]
    np.testing.assert_allclose(
        built_in.x_des, [5, -(1.5 + math.sqrt(2) / 2), 0.2 + math.sqrt(2) / 2, math.pi / 2],
        rtol=0, atol=1e-15)
    np.testing.assert_allclose(built_in.q0[1], [0, -(3 + math.sqrt(2)), -math.pi / 4, -math.pi / 4])
    assert len(built_in.obstacles) == 1
    assert built_in.obstacles[0]["center"].shape == (3,)


def test_dict_round_trip_gives_the_same_scenario():
    paper = cotrans.paper_scenario()
    d = paper.to_dict()
    assert d["agents"][0]["name"] == "agent1"
    again = cotrans.scenario_from_dict(d)
    assert again.to_yaml() == paper.to_yaml()
    assert again.digest() == paper.digest()


def test_dict_edits_are_applied_and_numpy_values_accepted():
    d = cotrans.paper_scenario().to_dict()
    d["duration"] = 7
    d["object"]["goal"] = np.array([4.0, -(1.5 + math.sqrt(2) / 2), 0.2 + math.sqrt(2) / 2,
                                    math.pi / 2])
    d["agents"][0]["q"] = [0.5, 0, "pi/4", "pi/4"]  # expressions as text, as in a file
    sc = cotrans.scenario_from_dict(d)
    assert sc.duration == 7.0
    assert sc.x_des[0] == 4.0
    assert sc.q0[0][2] == math.pi / 4


def test_bad_field_raises_value_error_naming_the_field():
    d = cotrans.paper_scenario().to_dict()
    d["agents"][1]["grasp"]["p_EO"] = [0, 0]
    with pytest.raises(ValueError, match=r"agents\[1\]\.grasp\.p_EO: 3 numbers expected, got 2"):
        cotrans.scenario_from_dict(d)


def test_unknown_field_and_bad_value_are_errors():
    d = cotrans.paper_scenario().to_dict()
    d["object"]["colour"] = "red"
    with pytest.raises(ValueError, match=r"object\.colour"):
        cotrans.scenario_from_dict(d)
    d = cotrans.paper_scenario().to_dict()
    d["object"]["mass"] = -1
    with pytest.raises(ValueError, match=r"object\.mass"):
        cotrans.scenario_from_dict(d)
    with pytest.raises(TypeError, match=r"object\.mass"):
        d["object"]["mass"] = object()
        cotrans.scenario_from_dict(d)


def test_file_errors(source_dir, tmp_path):
    with pytest.raises(FileNotFoundError):
        cotrans.load_scenario(tmp_path / "missing.yaml")
    bad = os.path.join(source_dir, "tests", "data", "bad_grasp.yaml")
    with pytest.raises(ValueError, match="bad_grasp.yaml"):
        cotrans.load_scenario(bad)
    with pytest.raises(ValueError, match=r"<text>:1"):
        cotrans.load_scenario_string("name: [", "<text>")


def test_urdf_scenario_from_a_dict_with_base_dir(source_dir):
    path = os.path.join(source_dir, "scenarios", "urdf_team.yaml")
    d = cotrans.yaml_to_dict(open(path).read())
    assert d["agents"][0]["robot"]["file"] == "../robots/planar_mobile_manipulator.urdf"
    sc = cotrans.scenario_from_dict(d, base_dir=os.path.dirname(path))
    assert sc.to_yaml() == cotrans.load_scenario(path).to_yaml()


def test_version_is_the_projects(source_dir):
    with open(os.path.join(source_dir, "CMakeLists.txt")) as f:
        assert "project(cotrans VERSION " + cotrans.__version__ + " " in f.read()


SCENARIOS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenarios")


@pytest.mark.parametrize("name", sorted(f for f in os.listdir(SCENARIOS) if f.endswith(".yaml")))
def test_every_shipped_scenario_survives_the_dict_round_trip(source_dir, name):
    sc = cotrans.load_scenario(os.path.join(source_dir, "scenarios", name))
    d = sc.to_dict()
    assert d["name"] == sc.name and len(d["agents"]) == sc.num_agents
    assert cotrans.scenario_from_dict(d).to_yaml() == sc.to_yaml()


def test_scenarios_pickle_and_copy(source_dir):
    import copy
    import pickle
    sc = cotrans.load_scenario(os.path.join(source_dir, "scenarios", "urdf_team.yaml"))
    again = pickle.loads(pickle.dumps(sc))
    assert again.to_yaml() == sc.to_yaml() and again.name == "urdf_team"
    assert copy.deepcopy(sc).digest() == sc.digest()


def test_scaling_scenarios_for_every_team_size():
    # docs/scaling.md: 2 to 16 agents around a plate sized for them; out of range: ValueError
    for n in (2, 5, 16):
        sc = cotrans.scaling_scenario(n, duration=3.0)
        assert sc.name == f"scaling-{n}" and sc.num_agents == n and sc.duration == 3.0
        assert cotrans.scaling_scenario(n, 3.0).to_yaml() == sc.to_yaml()  # deterministic
    for bad in (1, 17):
        with pytest.raises(ValueError, match="agents: 2 to 16 expected"):
            cotrans.scaling_scenario(bad)


def test_a_run_reports_its_cost_in_model_evaluations():
    r = cotrans.run(cotrans.scaling_scenario(2, duration=0.5), solver="sqp-rti")
    for a in r.summary["agents"]:
        unit = a["model_evaluation_us"]
        assert unit > 0
        assert a["solve_cost_evaluations"]["p50"] == pytest.approx(
            1e3 * a["solve_time_ms"]["p50"] / unit)
    assert r.summary["machine"]["cores"] > 0
    assert r.summary["transport"]["prediction_bytes"] > 0
