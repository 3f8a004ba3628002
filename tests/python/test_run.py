"""Closed-loop runs from Python: the summary is the CLI's summary.json, the trajectory its
trajectory.csv, for the same run; the options are the CLI's; the GIL is released."""
import csv
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import cotrans

# fields that measure the machine, not the run
TIMING = {"wall_time_s", "solve_time_ms", "preparation_time_ms", "feedback_time_ms",
          "prefetch_time_ms", "model_evaluation_us", "solve_cost_evaluations",
          "preparation_cost_evaluations", "feedback_cost_evaluations",
          "prefetch_cost_evaluations", "solve_with_prefetch_cost_evaluations"}


def without_timing(v):
    if isinstance(v, dict):
        return {k: without_timing(x) for k, x in v.items() if k not in TIMING}
    if isinstance(v, list):
        return [without_timing(x) for x in v]
    return v


@pytest.fixture(scope="module")
def cli_run(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    proc = subprocess.run([cli, "run", "--solver", "sqp-rti", "--duration", "15", "--no-plots",
                           "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr  # converged, every hard constraint held
    return out, proc.returncode


def test_summary_is_the_clis_summary_json(paper_run, cli_run):
    out, rc = cli_run
    with open(out / "summary.json") as f:
        cli = json.load(f)
    py = paper_run.summary
    assert list(py.keys()) == list(cli.keys())  # the same fields in the same order
    assert without_timing(py) == without_timing(cli)
    assert py["converged"] is True and py["constraints"]["all_held"] is True
    assert py["constraints"]["violations"] == [] and py["constraints"]["states_checked"] > 1500
    assert 5.0 < py["time_to_converge_s"] < 15.0
    assert py["solver"] == "sqp-rti" and py["controller"] == "decentralized"
    assert py["steps"] == 150 and py["sim_time_s"] == pytest.approx(15.0)
    assert paper_run.exit_code == rc == 0
    assert paper_run.constraints_held and paper_run.converged


def test_trajectory_is_the_clis_trajectory_csv(paper_run, cli_run):
    out, _ = cli_run
    with open(out / "trajectory.csv") as f:
        header = next(csv.reader(f))
    cli = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    tr = paper_run.trajectory
    assert tr.columns == header
    assert tr.table.shape == cli.shape == (1501, len(header))
    np.testing.assert_allclose(tr.table, cli, rtol=1e-11, atol=1e-12)  # the CSV's 12 digits


def test_trajectory_arrays_have_the_csv_columns(paper_run):
    tr = paper_run.trajectory
    n = len(tr)
    assert tr.t.shape == (n,) and tr.t[0] == 0.0 and tr.t[-1] == pytest.approx(15.0)
    assert tr.x_O.shape == tr.v_O.shape == (n, 4)
    assert len(tr.q) == len(tr.qd) == len(tr.u) == len(tr.e) == 3
    for i in range(3):
        assert tr.q[i].shape == tr.qd[i].shape == tr.u[i].shape == (n, 4)
        assert tr.e[i].shape == (n, 8) and tr.p_E[i].shape == tr.p_B[i].shape == (n, 3)
        a = str(i + 1)
        np.testing.assert_array_equal(tr.q[i][:, 3], tr.column("q" + a + "_4"))
        np.testing.assert_array_equal(tr.u[i][:, 0], tr.column("u" + a + "_fx"))
        np.testing.assert_array_equal(tr.e[i][:, 7], tr.column("e" + a + "_wx"))
    np.testing.assert_allclose(tr.x_O[0], paper_run.summary["x_O_start"], atol=1e-12)
    np.testing.assert_allclose(tr.x_O[-1], paper_run.summary["x_O_final"], atol=1e-12)
    assert tr.margins["singularity_margin"].min() >= paper_run.summary["min_singularity_margin"]
    assert np.all(np.abs(np.hstack(tr.u)) <= 8.5 + 1e-9)
    # the plate went from x = 0 to the goal x = 5, within the convergence radius
    assert tr.x_O[0, 0] == pytest.approx(0.0, abs=1e-12)
    goal = np.array(paper_run.summary["x_O_goal"])
    assert np.linalg.norm(tr.x_O[-1, :3] - goal[:3]) < paper_run.summary["converged_position_m"]
    with pytest.raises(KeyError, match="nope"):
        tr.column("nope")


def test_write_gives_the_clis_files(paper_run, tmp_path):
    paper_run.write(tmp_path)
    with open(tmp_path / "summary.json") as f:
        assert json.load(f) == paper_run.summary
    again = cotrans.load_scenario(tmp_path / "scenario.yaml")
    assert again.duration == 15.0


def test_bad_options_are_value_errors():
    sc = cotrans.paper_scenario()
    with pytest.raises(ValueError, match="controller"):
        cotrans.run(sc, controller="telepathic", duration=0.2)
    with pytest.raises(ValueError, match="solver.*sqp-rti"):
        cotrans.run(sc, solver="newton", duration=0.2)
    with pytest.raises(ValueError, match="duration"):
        cotrans.run(sc, duration=-1.0)
    with pytest.raises(ValueError, match="plant"):
        cotrans.run(sc, plant="lego", duration=0.2)
    with pytest.raises(ValueError, match="kill-agent"):
        cotrans.run(sc, kill_agent=7, kill_at=1.0, duration=0.2)


def test_default_solver_is_the_clis():
    # cotrans.run's default solver is `cotrans run`'s, sqp-rti (docs/solvers.md)
    r = cotrans.run(cotrans.paper_scenario(), duration=0.3)
    assert r.summary["solver"] == "sqp-rti"


def test_centralized_and_mujoco_runs():
    sc = cotrans.paper_scenario()
    r = cotrans.run(sc, controller="centralized", solver="sqp-rti", duration=0.5)
    assert r.summary["controller"] == "centralized" and len(r.summary["agents"]) == 1
    m = cotrans.run(sc, solver="sqp-rti", plant="mujoco", duration=0.5)
    assert m.summary["plant"] == "mujoco" and m.summary["weld_violation"] is not None
    assert m.constraints_held


def test_progress_is_reported_and_its_exception_stops_the_run():
    seen = []
    r = cotrans.run(cotrans.paper_scenario(), solver="sqp-rti", duration=0.5,
                    progress=seen.append)
    assert len(seen) == 5 and seen[-1] == pytest.approx(1.0) and r.summary["steps"] == 5

    def fail(p):
        if p > 0.3:
            raise RuntimeError("enough at %.1f" % p)

    with pytest.raises(RuntimeError, match="enough at 0.4"):
        cotrans.run(cotrans.paper_scenario(), solver="sqp-rti", duration=1.0, progress=fail)


def test_the_gil_is_released_while_the_loop_runs():
    # a run in another thread while this one keeps stepping: with the GIL held by the run, this
    # loop would stand still for the whole run (its longest gap: the run's wall time)
    result = {}

    def work():
        result["run"] = cotrans.run(cotrans.paper_scenario(), solver="sqp-rti", duration=20.0)

    t = threading.Thread(target=work)
    last = time.monotonic()
    longest = 0.0
    t.start()
    while "run" not in result:
        now = time.monotonic()
        longest = max(longest, now - last)
        last = now
    t.join()
    assert result["run"].summary["steps"] == 200
    wall = result["run"].summary["wall_time_s"]
    assert wall > 0.1 and longest < 0.5 * wall, (longest, wall)


def test_ctrl_c_stops_the_run_with_keyboard_interrupt():
    code = ("import sys, cotrans\n"
            "def tell(p):\n"
            "    if p < 0.01: print('running', flush=True)\n"
            "try:\n"
            "    cotrans.run(cotrans.paper_scenario(), solver='sqp-rti', progress=tell)\n"
            "except KeyboardInterrupt:\n"
            "    print('interrupted', flush=True)\n"
            "    sys.exit(7)\n")
    proc = subprocess.Popen([os.environ.get("COTRANS_PYTHON", "/usr/bin/python3"), "-c", code],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "running"
    start = time.monotonic()
    proc.send_signal(2)  # SIGINT
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 7, err
    assert "interrupted" in out
    assert time.monotonic() - start < 10  # at the next sampling instant, not after 60 s


def test_trajectory_of_a_six_dimensional_team(source_dir):
    # scenarios/aerial.yaml: two 9-joint aerial manipulators, a 6-D task
    sc = cotrans.load_scenario(os.path.join(source_dir, "scenarios", "aerial.yaml"))
    tr = cotrans.run(sc, solver="sqp-rti", duration=0.3).trajectory
    assert len(tr) == 31
    for i, robot in enumerate(sc.robots):
        a = str(i + 1)
        assert robot.nq == 9
        assert tr.q[i].shape == tr.qd[i].shape == (31, 9)
        assert tr.u[i].shape == (31, 6) and tr.e[i].shape == (31, 12)
        np.testing.assert_array_equal(tr.qd[i][:, 8], tr.column("qd" + a + "_9"))
        np.testing.assert_array_equal(tr.u[i][:, 5], tr.column("u" + a + "_mz"))
        np.testing.assert_array_equal(tr.e[i][:, 0], tr.column("e" + a + "_x"))
        np.testing.assert_array_equal(tr.e[i][:, 11], tr.column("e" + a + "_wz"))
        # the logged end effector is forward kinematics of the logged q
        np.testing.assert_allclose(tr.p_E[i][-1], robot.forward_kinematics(tr.q[i][-1])["p_E"],
                                   atol=1e-12)


def test_killed_leader_fails_over_as_with_the_cli():
    # `cotrans run --kill-agent 1 --kill-at 2`: agent 2 takes the leader's problem over
    r = cotrans.run(cotrans.paper_scenario(), solver="sqp-rti", duration=4.0, kill_agent=1,
                    kill_at=2.0)
    f = r.summary["transport"]["failover"]
    assert f["kill"] == {"agent": 1, "at_s": 2.0, "restart_at_s": None}
    assert f["failovers"] == 1 and f["epoch"] == 1
    assert len(r.events) == 1 and "2>3, passive 1" in r.events[0]
    assert r.constraints_held
    with pytest.raises(ValueError, match="decentralized"):
        cotrans.run(cotrans.paper_scenario(), controller="centralized", duration=1.0,
                    kill_agent=1, kill_at=0.5)
