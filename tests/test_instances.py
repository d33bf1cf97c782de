"""The 24 paper instances: present, on clear free pixels, connected, moved only where needed."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import ndimage

from habc_gym import _paths
from habc_gym.errors import InputError
from habc_gym.grid import GridMap
from habc_gym.instances import (
    CLEAR_INSTANCE_NAMES,
    CLEAR_SUFFIX,
    INSTANCE_NAMES,
    Instance,
    get_instance,
    instance_grid,
    load_clear_instances,
    load_instances,
)

REPO_ROOT = Path(__file__).resolve().parents[1]
CONFIG = REPO_ROOT / "configs" / "instances.yml"

# Table 1 of the paper, typed in again here (independently of scripts/make_instances.py).
TABLE1 = {
    "A": [((30, 30), (470, 460)), ((445, 45), (75, 480)), ((235, 25), (250, 485)), ((25, 265), (465, 280))],
    "B": [((15, 15), (445, 455)), ((415, 15), (55, 470)), ((245, 20), (255, 485)), ((15, 235), (480, 265))],
    "C": [((17, 61), (443, 479)), ((477, 67), (23, 440)), ((248, 18), (216, 478)), ((18, 265), (451, 238))],
    "D": [((40, 40), (455, 450)), ((455, 45), (48, 458)), ((228, 24), (235, 470)), ((37, 245), (459, 259))],
    "E": [((75, 60), (400, 440)), ((370, 80), (105, 440)), ((220, 60), (220, 445)), ((105, 275), (380, 275))],
    "F": [((90, 110), (320, 415)), ((400, 90), (115, 409)), ((244, 90), (230, 415)), ((100, 285), (420, 280))],
}
MIN_CLEARANCE = 2.0


def analyse(grid: GridMap) -> tuple[np.ndarray, np.ndarray]:
    """Clearance field (virtual occupied ring outside) and 4-connected free-component labels."""
    ring = np.pad(grid.occupied, 1, constant_values=True)
    clearance = ndimage.distance_transform_edt(~ring)[1:-1, 1:-1]
    labels, _ = ndimage.label(~grid.occupied)  # default structure: 4-connectivity
    return clearance, labels


@pytest.fixture(scope="module")
def instances() -> dict[str, Instance]:
    return load_instances()


@pytest.fixture(scope="module")
def fields() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    return {letter: analyse(instance_grid(f"{letter}_MD")) for letter in TABLE1}


def test_all_24_in_order(instances: dict[str, Instance]) -> None:
    assert len(INSTANCE_NAMES) == 24
    assert INSTANCE_NAMES[:5] == ("A_MD", "A_SD", "A_HA", "A_VA", "B_MD") and INSTANCE_NAMES[-1] == "F_VA"
    assert tuple(instances) == INSTANCE_NAMES


def test_paper_coordinates_are_table_1(instances: dict[str, Instance]) -> None:
    for letter, pairs in TABLE1.items():
        for direction, (start, goal) in zip(("MD", "SD", "HA", "VA"), pairs, strict=True):
            inst = instances[f"{letter}_{direction}"]
            assert inst.paper_start == start and inst.paper_goal == goal, inst.name


def test_maps_and_kinds(instances: dict[str, Instance]) -> None:
    kinds = {"A": "irregular", "B": "street", "C": "forest", "D": "indoor", "E": "laser", "F": "laser"}
    for inst in instances.values():
        assert inst.kind == kinds[inst.name[0]]
        assert inst.map_path.is_file() and inst.map_path.name.startswith(inst.name[0] + "_")
        assert inst.map_path.parent == REPO_ROOT / "maps"
        assert instance_grid(inst.name).shape == (500, 500)


@pytest.mark.parametrize("name", INSTANCE_NAMES)
def test_endpoints_clear_and_connected(name: str, instances: dict[str, Instance], fields: dict) -> None:
    inst = instances[name]
    clearance, labels = fields[name[0]]
    grid = instance_grid(name)
    component = []
    for point in (inst.start, inst.goal):
        x, y = point
        assert x == int(x) and y == int(y) and grid.contains(x, y)
        assert not grid.is_occupied(x, y)
        assert clearance[int(y), int(x)] >= MIN_CLEARANCE
        component.append(labels[int(y), int(x)])
    assert component[0] == component[1] != 0, f"{name}: start and goal are not 4-connected"


@pytest.mark.parametrize("name", INSTANCE_NAMES)
def test_moved_only_when_needed_and_to_the_nearest(name: str, instances: dict[str, Instance], fields: dict) -> None:
    inst = instances[name]
    clearance, labels = fields[name[0]]
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    ok = (labels == int(np.argmax(sizes))) & (clearance >= MIN_CLEARANCE)
    rows, cols = np.nonzero(ok)
    raw = yaml.safe_load(CONFIG.read_text())["instances"][name]
    for role, used, paper in (("start", inst.start, inst.paper_start), ("goal", inst.goal, inst.paper_goal)):
        px, py = int(paper[0]), int(paper[1])
        moved = math.dist(used, paper)
        assert raw[f"{role}_moved_px"] == pytest.approx(moved, abs=1e-3)
        if ok[py, px]:
            assert used == paper
        else:
            nearest = np.sqrt(((rows - py) ** 2 + (cols - px) ** 2).min())
            assert moved == pytest.approx(nearest)
            assert ok[int(used[1]), int(used[0])]


def test_unknown_name() -> None:
    with pytest.raises(InputError) as exc:
        get_instance("G_MD")
    message = str(exc.value)
    assert "'G_MD'" in message and "A_MD" in message and "F_VA" in message and "\n" not in message
    assert get_instance("C_HA").name == "C_HA"


def test_grid_is_cached() -> None:
    assert instance_grid("B_MD") is instance_grid("B_SD")


def test_data_folder_override(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(_paths.DATA_ENV, str(tmp_path))
    with pytest.raises(InputError, match="configs"):
        load_instances()
    (tmp_path / "configs").mkdir()
    (tmp_path / "maps").mkdir()
    shutil.copyfile(CONFIG, tmp_path / "configs" / "instances.yml")
    shutil.copyfile(REPO_ROOT / "maps" / "D_indoor.png", tmp_path / "maps" / "D_indoor.png")
    moved = load_instances()
    assert moved["D_HA"].map_path == tmp_path / "maps" / "D_indoor.png"
    assert get_instance("D_HA").map_path.is_file()
    monkeypatch.delenv(_paths.DATA_ENV)
    assert load_instances()["D_HA"].map_path == REPO_ROOT / "maps" / "D_indoor.png"


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("instances: []\n", "top-level 'instances:'"),
        ("instances:\n  X: {map: m.png, kind: lunar, start: [1, 1], goal: [2, 2]}\n", "kind 'lunar'"),
        ("instances:\n  X: {map: m.png, kind: laser, start: [1], goal: [2, 2]}\n", "start [1]"),
        ("instances:\n  X: {kind: laser, start: [1, 1], goal: [2, 2]}\n", "map None"),
        ("instances: [\n", "cannot be read as YAML"),
    ],
)
def test_bad_instances_file(tmp_path: Path, text: str, fragment: str) -> None:
    path = tmp_path / "i.yml"
    path.write_text(text)
    with pytest.raises(InputError) as exc:
        load_instances(path, maps_dir=tmp_path)
    assert fragment in str(exc.value) and "\n" not in str(exc.value)
    with pytest.raises(InputError, match="not found"):
        load_instances(tmp_path / "none.yml", maps_dir=tmp_path)


@pytest.mark.parametrize("name", INSTANCE_NAMES)
def test_every_instance_gets_an_initial_population(name: str) -> None:
    """The planner can start on every shipped instance (RRT* finds pop_size feasible paths)."""
    from habc_gym.planner import HABCGA
    from habc_gym.problem import Problem

    inst = get_instance(name)
    problem = Problem(instance_grid(name), inst.start, inst.goal)
    planner = HABCGA(problem, seed=0)
    planner.initialise()
    assert len(planner.population) == 20
    assert all(problem.path_feasible(ind.points) for ind in planner.population)


CLEAR = 5.0


@pytest.mark.parametrize("name", INSTANCE_NAMES)
def test_clear_twin_keeps_table_1_with_5_px_clearance_at_the_nearest_pixel(name: str, fields: dict) -> None:
    twin = get_instance(name + CLEAR_SUFFIX)
    assert twin.name == name + "_clear" and twin.map_path == get_instance(name).map_path
    assert (twin.paper_start, twin.paper_goal) == (get_instance(name).paper_start, get_instance(name).paper_goal)
    clearance, labels = fields[name[0]]
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    ok = (labels == int(np.argmax(sizes))) & (clearance >= CLEAR)
    rows, cols = np.nonzero(ok)
    for used, paper in ((twin.start, twin.paper_start), (twin.goal, twin.paper_goal)):
        assert ok[int(used[1]), int(used[0])], f"{twin.name}: {used} has clearance < {CLEAR} px"
        nearest = np.sqrt(((rows - paper[1]) ** 2 + (cols - paper[0]) ** 2).min())
        assert math.dist(used, paper) == pytest.approx(nearest)


def test_clear_set_is_its_own_file_and_the_main_set_is_unchanged() -> None:
    assert tuple(load_clear_instances()) == CLEAR_INSTANCE_NAMES == tuple(n + "_clear" for n in INSTANCE_NAMES)
    assert tuple(load_instances()) == INSTANCE_NAMES  # the 24 originals alone
    # most main-set endpoints sit 2 px from an obstacle; none of the clear set does
    main = [c for inst in yaml.safe_load(CONFIG.read_text())["instances"].values()
            for c in (inst["start_clearance_px"], inst["goal_clearance_px"])]
    clear = [c for inst in yaml.safe_load((REPO_ROOT / "configs" / "instances_clear.yml").read_text())[
        "instances"].values() for c in (inst["start_clearance_px"], inst["goal_clearance_px"])]
    assert sum(c < 2.5 for c in main) > 12 and min(clear) >= CLEAR
    with pytest.raises(InputError, match="'G_MD_clear'.*_clear"):
        get_instance("G_MD_clear")
