"""``habc-gym plan`` and ``habc_gym.plan`` at the edges: the default preset, input a user may type
(fuzzed: corrupt files, odd suffixes, NaN, inf, huge and negative values, unwritable paths), the
vertex cap, world coordinates of ROS maps and the progress line."""

from __future__ import annotations

import contextlib
import inspect
import io
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import CHECKER_PATH as CONF_CHECKER
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import habc_gym
from habc_gym import cli
from habc_gym.cli import main
from habc_gym.config import preset
from habc_gym.defaults import CARDLESS_POLICY_PRESET, PLAN_PRESET, run_settings
from habc_gym.errors import HabcError, InputError
from habc_gym.grid.io import load_map

REPO = Path(__file__).resolve().parents[1]
#: The external independent checker (as in conftest.py): used when present.
CHECKER_PATH = CONF_CHECKER or Path("/nonexistent")

GOOD = ["--start", "5", "5", "--goal", "25", "25", "--generations", "2"]


@pytest.fixture
def files(tmp_path: Path) -> Path:
    """A folder of maps and configs, good and bad."""
    np.save(tmp_path / "ok.npy", np.zeros((30, 30), dtype=bool))
    (tmp_path / "bad.png").write_bytes(bytes(range(7, 250)))
    (tmp_path / "empty.png").write_bytes(b"")
    (tmp_path / "empty.map").write_text("")
    (tmp_path / "short.map").write_text("type octile\nheight 3\nwidth 3\nmap\n..\n")
    (tmp_path / "bad.yaml").write_text("image: [1, 2\n")
    (tmp_path / "noimg.yaml").write_text("image: nothere.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    (tmp_path / "nanres.yaml").write_text("image: ok.pgm\nresolution: .nan\norigin: [0, 0, 0]\n")
    (tmp_path / "map.txt").write_text("hi\n")
    (tmp_path / "adir").mkdir()
    np.save(tmp_path / "str.npy", np.array(["a", "b"]))
    np.save(tmp_path / "three.npy", np.zeros((2, 2, 2)))
    np.save(tmp_path / "empty.npy", np.zeros((0, 0)))
    (tmp_path / "badcfg.yml").write_text("pop_size: [1\n")
    (tmp_path / "bigcfg.yml").write_text("pop_size: 1e9\n")
    return tmp_path


def one_error_line(err: str) -> str:
    assert "Traceback" not in err, err
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert err.startswith(("error: ", "no feasible path: ")), err
    return err


# -- the default preset ----------------------------------------------------------------------------
def test_the_default_preset_is_fast_for_the_cli_and_plan_and_paper_stays_named() -> None:
    assert PLAN_PRESET == "fast" and CARDLESS_POLICY_PRESET == "paper"
    assert inspect.signature(habc_gym.plan).parameters["preset"].default is None
    plan_args = cli.build_parser().parse_args(["plan", "--instance", "A_MD"])
    assert plan_args.preset is None and run_settings("plan", policy=plan_args.policy).preset == PLAN_PRESET
    assert run_settings("plan", policy=object()).preset == CARDLESS_POLICY_PRESET
    assert preset("paper").restart_roadmap_share == 0.0 != preset(PLAN_PRESET).restart_roadmap_share


def test_plan_without_a_preset_runs_fast_and_paper_on_request(tmp_path: Path, files: Path) -> None:
    runs = {}
    for name, extra in (("default", []), ("paper", ["--preset", "paper"]), ("fast", ["--preset", "fast"])):
        out = tmp_path / f"{name}.json"
        assert main(["plan", str(files / "ok.npy"), *GOOD, "--seed", "1", "--out", str(out), "--quiet"]
                    + extra) == 0
        runs[name] = json.loads(out.read_text())
    assert runs["default"]["settings"] == runs["fast"]["settings"] != runs["paper"]["settings"]
    assert runs["default"]["path"] == runs["fast"]["path"]
    assert runs["paper"]["settings"]["polish"] is False and runs["paper"]["simplify"] is None
    occ = np.zeros((30, 30), dtype=bool)
    direct = habc_gym.plan(occ, (5, 5), (25, 25), generations=2, seed=1)
    assert direct.settings == runs["fast"]["settings"]


# -- start == goal, the figure's suffix ------------------------------------------------------------
def test_start_equal_to_goal_is_one_clear_error(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", str(files / "ok.npy"), "--start", "15", "15", "--goal", "15", "15"]) == 2
    assert "coincide" in one_error_line(capsys.readouterr().err)
    with pytest.raises(InputError, match="coincide"):
        habc_gym.plan(np.zeros((30, 30), dtype=bool), (15, 15), (15.0, 15.0 + 1e-12), generations=2)
    near = habc_gym.plan(np.zeros((30, 30), dtype=bool), (15, 15), (15.0, 15.001), generations=2)
    assert near.vertices == 2 and near.length == pytest.approx(0.001)


@pytest.mark.parametrize(("extra", "needle"), [
    (["--figure", "{tmp}/out.txt"], "expected a picture file"),
    (["--figure", "{tmp}/noext"], "expected a picture file"),
    (["--figure", "{tmp}/adir/x.png/y.png"], "does not exist"),
    (["--out", "{tmp}/adir"], "is a folder"),
    (["--out", "{tmp}/bad.png/r.json"], "is not a folder"),
    (["--out", "{tmp}/same.png", "--figure", "{tmp}/same.png"], "two files"),
])
def test_outputs_are_checked_before_planning(extra: list[str], needle: str, files: Path,
                                             monkeypatch: pytest.MonkeyPatch,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    def no_planning(*_: object, **__: object) -> None:
        raise AssertionError("planned before the outputs were checked")

    monkeypatch.setattr(habc_gym.api, "plan", no_planning)
    args = ["plan", str(files / "ok.npy"), *GOOD] + [a.replace("{tmp}", str(files)) for a in extra]
    assert main(args) == 2
    assert needle in one_error_line(capsys.readouterr().err)


def test_a_map_with_an_instance_is_refused(files: Path, monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    """``--instance`` gives a map, a start and a goal: with a MAP too it would plan on MAP with the
    instance's endpoints and label the result with the instance (as ``--scen`` with ``--start``)."""
    monkeypatch.setattr(habc_gym.api, "plan", lambda *_, **__: pytest.fail("planned"))
    assert main(["plan", str(files / "ok.npy"), "--instance", "A_MD", "--generations", "2"]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "--instance A_MD" in line and "ok.npy" in line and "not both" in line


def _plan_into(target: Path, files: Path) -> int:
    return main(["plan", str(files / "ok.npy"), *GOOD, "--out", str(target), "--quiet"])


def test_out_through_a_symlink_updates_the_file_it_names(files: Path) -> None:
    real = files / "real.json"
    real.write_text("old\n")
    link = files / "link.json"
    link.symlink_to(real)
    assert _plan_into(link, files) == 0
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert json.loads(real.read_text())["feasible"] is True
    dangling = files / "dangling.json"
    dangling.symlink_to(files / "new.json")
    assert _plan_into(dangling, files) == 0
    assert dangling.is_symlink() and json.loads((files / "new.json").read_text())["feasible"] is True


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs")
def test_out_into_a_fifo_is_written_through_to_its_reader(files: Path) -> None:
    import threading

    fifo = files / "pipe"
    os.mkfifo(fifo)
    got: list[str] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()), daemon=True)
    reader.start()
    assert _plan_into(fifo, files) == 0
    reader.join(timeout=60)
    assert fifo.exists() and not fifo.is_file()  # still the FIFO, not a file put in its place
    assert got and json.loads(got[0])["feasible"] is True
    assert not list(files.glob("pipe*.tmp"))


@pytest.mark.skipif(not (hasattr(os, "geteuid") and os.geteuid() == 0), reason="device nodes need root")
def test_out_onto_a_device_node_writes_through_and_a_full_device_is_refused(
        files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import stat

    null, full = files / "null", files / "full"
    os.mknod(null, 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # what /dev/null and /dev/full are
    os.mknod(full, 0o666 | stat.S_IFCHR, os.makedev(1, 7))
    assert _plan_into(null, files) == 0
    assert stat.S_ISCHR(null.stat().st_mode)
    assert _plan_into(full, files) == 2
    assert "cannot write result" in one_error_line(capsys.readouterr().err) and stat.S_ISCHR(full.stat().st_mode)


@pytest.mark.skipif(os.geteuid() == 0 if hasattr(os, "geteuid") else True, reason="root writes anywhere")
def test_an_unwritable_folder_is_refused_before_planning(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    locked = files / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        assert main(["plan", str(files / "ok.npy"), *GOOD, "--out", str(locked / "r.json")]) == 2
        assert "cannot write" in one_error_line(capsys.readouterr().err)
    finally:
        locked.chmod(0o700)


def test_every_picture_suffix_offered_is_one_matplotlib_writes(tmp_path: Path, files: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    supported = set(FigureCanvasAgg.get_supported_filetypes())
    assert {s.lstrip(".") for s in cli.FIGURE_SUFFIXES} <= supported
    for suffix in (".svg", ".pdf"):
        fig = tmp_path / f"p{suffix}"
        assert main(["plan", str(files / "ok.npy"), *GOOD, "--figure", str(fig), "--quiet"]) == 0
        assert fig.stat().st_size > 500


# -- fuzzing: what a user types --------------------------------------------------------------------
FUZZ = [
    # (map, extra arguments, expected exit code, text the line must hold)
    ("bad.png", GOOD, 2, "bad.png"), ("empty.png", GOOD, 2, "empty"), ("empty.map", GOOD, 2, "empty.map"),
    ("short.map", GOOD, 2, "short.map"), ("bad.yaml", GOOD, 2, "bad.yaml"), ("noimg.yaml", GOOD, 2, "nothere"),
    ("nanres.yaml", GOOD, 2, "resolution"), ("map.txt", GOOD, 2, ".txt"), ("adir", GOOD, 2, "directory"),
    ("str.npy", GOOD, 2, "2D"), ("three.npy", GOOD, 2, "2D"), ("empty.npy", GOOD, 2, "empty"),
    ("missing.png", GOOD, 2, "missing.png"), ("/dev/null", GOOD, 2, "/dev/null"),
    ("ok.npy", ["--start", "nan", "5", "--goal", "25", "25"], 2, "finite"),
    ("ok.npy", ["--start", "inf", "5", "--goal", "25", "25"], 2, "finite"),
    ("ok.npy", ["--start", "1e308", "5", "--goal", "25", "25"], 2, "off the map"),
    ("ok.npy", ["--start", "-5", "5", "--goal", "25", "25"], 2, "off the map"),
    ("ok.npy", ["--start", "5", "5", "--goal", "25", "-0.6"], 2, "off the map"),
    ("ok.npy", ["--start", "x", "5", "--goal", "25", "25"], 2, "--start"),
    ("ok.npy", ["--start", "5", "5", "--goal", "25", "25", "--seconds", "nan"], 2, "--seconds"),
    ("ok.npy", ["--start", "5", "5", "--goal", "25", "25", "--seconds", "inf"], 2, "--seconds"),
    ("ok.npy", ["--start", "5", "5", "--goal", "25", "25", "--seconds", "-1"], 2, "--seconds"),
    ("ok.npy", ["--start", "5", "5", "--goal", "25", "25", "--generations", "1e3"], 2, "--generations"),
    ("ok.npy", ["--start", "5", "5", "--goal", "25", "25", "--evaluations", "-3"], 2, "--evaluations"),
    ("ok.npy", [*GOOD, "--seed", "-1"], 2, "--seed"), ("ok.npy", [*GOOD, "--seed", "1.5"], 2, "--seed"),
    ("ok.npy", [*GOOD, "--min-clearance", "nan"], 2, "--min-clearance"),
    ("ok.npy", [*GOOD, "--min-clearance", "-1"], 2, "--min-clearance"),
    ("ok.npy", [*GOOD, "--min-clearance", "1e308"], 2, "min_clearance"),
    ("ok.npy", [*GOOD, "--set", "pop_size=nan"], 2, "pop_size"),
    ("ok.npy", [*GOOD, "--set", "pop_size=1e9"], 2, "pop_size"),
    ("ok.npy", [*GOOD, "--set", "weights=7"], 2, "weights"),
    ("ok.npy", [*GOOD, "--set", "weights={length: .nan, safety: 1, smoothness: 1}"], 2, "length"),
    ("ok.npy", [*GOOD, "--set", "rrt_step=.inf"], 2, "rrt_step"),
    ("ok.npy", [*GOOD, "--set", "max_vertices=1"], 2, "max_vertices"),
    ("ok.npy", [*GOOD, "--set", "simplify_tolerance=-1"], 2, "simplify_tolerance"),
    ("ok.npy", [*GOOD, "--set", "p_c=[0"], 2, "--set"), ("ok.npy", [*GOOD, "--set", "=3"], 2, "''"),
    ("ok.npy", [*GOOD, "--config", "{tmp}/adir"], 2, "adir"),
    ("ok.npy", [*GOOD, "--config", "{tmp}/badcfg.yml"], 2, "badcfg.yml"),
    ("ok.npy", [*GOOD, "--config", "{tmp}/bigcfg.yml"], 2, "pop_size"),
    ("ok.npy", [*GOOD, "--config", "{tmp}/bad.png"], 2, "bad.png"),
    ("ok.npy", [*GOOD, "--preset", "../paper"], 2, "../paper"), ("ok.npy", [*GOOD, "--preset", "nope"], 2, "nope"),
    ("ok.npy", [*GOOD, "--unknown", "maybe"], 2, "--unknown"),
    ("ok.npy", [*GOOD, "--max-vertices", "1"], 2, "--max-vertices"),
    ("ok.npy", [*GOOD, "--max-vertices", "x"], 2, "--max-vertices"),
    ("ok.npy", [*GOOD, "--policy", "{tmp}/missing.zip"], 2, "missing.zip"),
    ("ok.npy", ["--start", "5", "5", "--goal", "5", "5"], 2, "coincide"),
    ("ok.npy", [*GOOD, "--seconds", "1"], 2, "not allowed"),
]


@pytest.mark.parametrize(("map_name", "extra", "code", "needle"), FUZZ,
                         ids=[f"{m}:{' '.join(e[-2:])}" for m, e, _, _ in FUZZ])
def test_fuzz_table_one_line_no_traceback(map_name: str, extra: list[str], code: int, needle: str, files: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    map_arg = map_name if map_name.startswith("/") else str(files / map_name)
    assert main(["plan", map_arg, *[a.replace("{tmp}", str(files)) for a in extra]]) == code
    assert needle in one_error_line(capsys.readouterr().err)


SUFFIXES = [".png", ".pgm", ".bmp", ".jpg", ".yaml", ".map", ".npy", ".txt", ""]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=400), suffix=st.sampled_from(SUFFIXES),
       start=st.tuples(st.floats(allow_nan=True, allow_infinity=True), st.floats(-5, 40)))
def test_hypothesis_garbage_files_and_values_give_one_line(data: bytes, suffix: str, start: tuple[float, float],
                                                           tmp_path: Path) -> None:
    target = tmp_path / f"fuzz{suffix}"
    target.write_bytes(data)
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["plan", str(target), "--start", repr(start[0]), repr(start[1]), "--goal", "1", "1",
                     "--generations", "1"])
    if code != 0:
        assert code in (2, 3)
        one_error_line(err.getvalue())


def test_the_console_script_prints_no_traceback(files: Path) -> None:
    for args in (["plan", str(files / "bad.yaml"), *GOOD], ["plan", str(files / "ok.npy"), *GOOD, "--figure", "x.txt"],
                 ["plan", str(files / "ok.npy"), "--start", "15", "15", "--goal", "15", "15"]):
        proc = subprocess.run([sys.executable, "-m", "habc_gym", *args], capture_output=True, text=True, cwd=REPO,
                              timeout=600)
        assert proc.returncode == 2 and proc.stdout == ""
        one_error_line(proc.stderr)


PLAN_FUZZ = [
    {"start": "ab"}, {"start": None}, {"start": (1, 2, 3)}, {"start": (math.nan, 1)}, {"start": (5j, 5)},
    {"goal": (math.inf, 3)}, {"goal": (1e308, 3)}, {"goal": (-1, 3)}, {"goal": (5, 5)},
    {"generations": 0}, {"generations": -1}, {"generations": 1.5}, {"generations": True}, {"generations": "3"},
    {"generations": None, "seconds": math.nan}, {"generations": None, "seconds": -1.0}, {"seconds": 1.0},
    {"seed": -1}, {"seed": 1.5}, {"seed": "a"}, {"preset": 3}, {"preset": "nope"}, {"preset": "../paper"},
    {"config": "paper"}, {"weights": 3}, {"unknown": "x"}, {"map": np.zeros((2, 2, 2))}, {"map": np.zeros((0, 0))},
    {"map": None}, {"map": 3}, {"map": "no/such/file.png"}, {"map": "."}, {"policy": 42}, {"pop_size": "x"},
    {"nonsense": 1}, {"max_vertices": 1}, {"simplify_tolerance": math.inf}, {"min_clearance": math.nan},
    {"min_clearance": 0}, {"map": np.ones((30, 30), dtype=bool)}, {"instance": 3}, {"callback": 3},
]


@pytest.mark.parametrize("change", PLAN_FUZZ, ids=[",".join(c) + f"-{i}" for i, c in enumerate(PLAN_FUZZ)])
def test_plan_fuzz_table_raises_only_one_line_errors(change: dict) -> None:
    kwargs = {"map": np.zeros((30, 30), dtype=bool), "start": (5, 5), "goal": (25, 25), "generations": 2, **change}
    kwargs = {k: v for k, v in kwargs.items() if v is not None or k in ("map", "start")}
    with pytest.raises(HabcError) as err:
        habc_gym.plan(**kwargs)
    assert "\n" not in str(err.value) and str(err.value)


@settings(max_examples=60, deadline=None)
@given(start=st.tuples(st.floats(), st.floats()), goal=st.tuples(st.floats(), st.floats()))
def test_hypothesis_plan_start_goal_either_plans_or_says_why(start: tuple[float, float],
                                                            goal: tuple[float, float]) -> None:
    occ = np.zeros((12, 12), dtype=bool)
    occ[4:8, 6] = True
    try:
        result = habc_gym.plan(occ, start, goal, generations=1, seed=0, preset="paper", pop_size=4,
                               rrt_iterations=300)
    except HabcError as exc:
        assert "\n" not in str(exc)
    else:
        assert result.feasible and result.mindis >= 1.0
        assert np.array_equal(result.path[0], start) and np.array_equal(result.path[-1], goal)


# -- the vertex cap and the checker ----------------------------------------------------------------
def run_checker(map_path: Path, result_path: Path) -> dict | None:
    if not CHECKER_PATH.is_file():
        return None
    proc = subprocess.run([sys.executable, str(CHECKER_PATH), str(map_path), str(result_path)], capture_output=True,
                          text=True, timeout=600)
    report = json.loads(proc.stdout)
    assert proc.returncode == 0, report
    return report


def test_max_vertices_returns_a_short_exact_path(tmp_path: Path) -> None:
    occ = np.zeros((60, 60), dtype=bool)
    occ[:, 30] = True
    occ[26:34, 30] = False
    map_path = tmp_path / "gap.npy"
    np.save(map_path, occ)
    runs = {}
    for cap in (None, 6):
        out = tmp_path / f"r{cap}.json"
        extra = [] if cap is None else ["--max-vertices", str(cap)]
        assert main(["plan", str(map_path), "--start", "5", "5", "--goal", "55", "50", "--generations", "20",
                     "--seed", "3", "--out", str(out), "--quiet", *extra]) == 0
        runs[cap] = json.loads(out.read_text())
        report = run_checker(map_path, out)
        if report is not None:
            assert report["objective"] == pytest.approx(runs[cap]["objective"], rel=1e-9)
    assert runs[6]["vertices"] == len(runs[6]["path"]) <= 6 < runs[None]["vertices"]
    assert runs[6]["simplify"]["max_vertices"] == 6 and runs[6]["settings"]["max_vertices"] == 6
    assert runs[None]["simplify"]["vertices_before"] > runs[None]["vertices"]


# -- world coordinates of ROS maps -----------------------------------------------------------------
@pytest.mark.parametrize(("name", "resolution", "origin"), [("willow-2010-02-18-0.10.yaml", 0.1, (0.0, 0.0, 0.0)),
                                                            ("turtlebot3_world.yaml", 0.05, (-10.0, -10.0, 0.0))])
def test_ros_maps_keep_resolution_and_origin(name: str, resolution: float, origin: tuple) -> None:
    grid = load_map(REPO / "maps" / name)
    meta = yaml.safe_load((REPO / "maps" / name).read_text())
    assert grid.resolution == resolution == meta["resolution"] and grid.origin == origin
    h, w = grid.shape
    # the lower-left pixel's centre lies half a cell from the origin; the top-right one at the far corner
    assert grid.pixel_to_world(0, h - 1) == pytest.approx((origin[0] + resolution / 2, origin[1] + resolution / 2))
    assert grid.pixel_to_world(w - 1, 0) == pytest.approx((origin[0] + (w - 0.5) * resolution,
                                                           origin[1] + (h - 0.5) * resolution))
    pts = np.array([[0.0, 0.0], [w - 1.0, h - 1.0], [12.5, 7.25]])
    back = np.column_stack(grid.world_to_pixel(*grid.path_to_world(pts).T))
    np.testing.assert_allclose(back, pts, atol=1e-9)


def write_yaml_map(folder: Path, yaw: float) -> Path:
    import cv2

    img = np.full((20, 30), 254, dtype=np.uint8)  # 30 wide, 20 high, all free
    cv2.imwrite(str(folder / "small.pgm"), img)
    path = folder / "small.yaml"
    path.write_text(f"image: small.pgm\nresolution: 0.5\norigin: [1.0, 2.0, {yaw!r}]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return path


def test_yaw_rotates_the_image_about_the_origin(tmp_path: Path) -> None:
    grid = load_map(write_yaml_map(tmp_path, math.pi / 2))
    # image axes: u to the right along the bottom row, v up; rotated by +90 degrees, u points to +y, v to -x
    assert grid.pixel_to_world(0, 19) == pytest.approx((1.0 - 0.25, 2.0 + 0.25))
    assert grid.pixel_to_world(29, 19) == pytest.approx((1.0 - 0.25, 2.0 + 29.5 * 0.5))
    assert grid.pixel_to_world(0, 0) == pytest.approx((1.0 - 19.5 * 0.5, 2.0 + 0.25))
    assert grid.world_to_pixel(*grid.pixel_to_world(3.5, 11.0)) == pytest.approx((3.5, 11.0))


@pytest.mark.parametrize("yaw", [0.0, math.pi / 2, -0.3])
def test_result_json_of_a_ros_map_holds_the_path_in_metres(yaw: float, tmp_path: Path) -> None:
    map_path = write_yaml_map(tmp_path, yaw)
    out = tmp_path / "r.json"
    assert main(["plan", str(map_path), "--start", "3", "3", "--goal", "26", "16", "--generations", "3",
                 "--out", str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    world = np.array(data["path_world"])
    path = np.array(data["path"])
    assert world.shape == path.shape
    c, s = math.cos(yaw), math.sin(yaw)
    u, v = (path[:, 0] + 0.5) * 0.5, (20 - 0.5 - path[:, 1]) * 0.5
    np.testing.assert_allclose(world, np.column_stack([1.0 + c * u - s * v, 2.0 + s * u + c * v]), atol=1e-12)
    # lengths agree: metres = pixels x resolution
    assert np.hypot(*np.diff(world, axis=0).T).sum() == pytest.approx(data["length"] * 0.5)
    run_checker(map_path, out)


def test_other_maps_have_no_world_path(tmp_path: Path) -> None:
    np.save(tmp_path / "m.npy", np.zeros((30, 30), dtype=bool))
    out = tmp_path / "r.json"
    assert main(["plan", str(tmp_path / "m.npy"), *GOOD, "--out", str(out), "--quiet"]) == 0
    assert "path_world" not in json.loads(out.read_text())


def test_turtlebot3_plan_writes_world_coordinates_the_checker_accepts(tmp_path: Path) -> None:
    map_path = REPO / "maps" / "turtlebot3_world.yaml"
    grid = load_map(map_path)
    free = np.argwhere(~grid.occupied)
    start, goal = free[len(free) // 3][::-1], free[2 * len(free) // 3][::-1]
    out = tmp_path / "r.json"
    code = main(["plan", str(map_path), "--start", *map(str, start), "--goal", *map(str, goal), "--generations", "3",
                 "--out", str(out), "--quiet"])
    if code != 0:
        pytest.skip("no path between the chosen cells")
    data = json.loads(out.read_text())
    np.testing.assert_allclose(data["path_world"], grid.path_to_world(np.array(data["path"])))
    assert all(-10.0 <= x <= -10.0 + grid.width * 0.05 for x, _ in data["path_world"])
    run_checker(map_path, out)


# -- the progress line ----------------------------------------------------------------------------
class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_reports_generations_and_best_f_without_changing_the_result() -> None:
    occ = np.zeros((30, 30), dtype=bool)
    occ[5:25, 15] = True
    stream = FakeTerminal()
    progress = cli.Progress(stream, delay=0.0, mininterval=0.0)
    seen = []

    def spy(planner: object) -> None:
        seen.append(planner.generation)  # type: ignore[attr-defined]
        progress(planner)

    with_bar = habc_gym.plan(occ, (5, 15), (25, 15), generations=6, seed=4, callback=spy)
    progress.close()
    plain = habc_gym.plan(occ, (5, 15), (25, 15), generations=6, seed=4)
    assert seen == list(range(7))  # after the initial population and after every generation
    np.testing.assert_array_equal(with_bar.path, plain.path)
    assert [h["objective"] for h in with_bar.history] == [h["objective"] for h in plain.history]
    text = stream.getvalue()
    assert "best f=" in text and "generation 6" in text and "100%" in text and " s left" in text


@pytest.mark.parametrize(("tty", "quiet", "shown"), [(True, False, True), (True, True, False), (False, False, False)])
def test_the_cli_shows_progress_only_on_a_terminal_and_not_quiet(tty: bool, quiet: bool, shown: bool, files: Path,
                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cli, "PROGRESS_DELAY", 0.0)
    monkeypatch.setattr(cli, "PROGRESS_INTERVAL", 0.0)
    err = FakeTerminal() if tty else io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["plan", str(files / "ok.npy"), *GOOD, *(["--quiet"] if quiet else [])]) == 0
    assert ("best f=" in err.getvalue()) is shown
    if not shown:
        assert err.getvalue() == ""


def test_a_short_run_on_a_terminal_shows_no_progress(files: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    err = FakeTerminal()
    monkeypatch.setattr(sys, "stderr", err)
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["plan", str(files / "ok.npy"), *GOOD]) == 0
    assert err.getvalue() == ""  # under PROGRESS_DELAY seconds
