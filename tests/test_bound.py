"""The lower bound ``w1 L* + w2 / C*``: its grid parts, hand cases, and that no path beats it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from habc_gym.bound import lower_bound
from habc_gym.cli import main
from habc_gym.geometry.grid_paths import STRETCH16, geodesic16, widest_level
from habc_gym.individual import Individual
from habc_gym.operators.polish import BandPolish

STREET = str(Path(__file__).resolve().parents[1] / "maps" / "B_street.png")


def test_geodesic16_is_exact_along_its_moves_and_stretches_at_most_stretch16() -> None:
    free = np.ones((41, 41), dtype=bool)
    assert geodesic16(free, (0, 0), (0, 10)) == pytest.approx(10.0)
    assert geodesic16(free, (0, 0), (10, 10)) == pytest.approx(10 * math.sqrt(2))
    assert geodesic16(free, (0, 0), (10, 5)) == pytest.approx(5 * math.sqrt(5))
    worst = 0.0
    for r in range(41):
        for c in range(1, 41):
            ratio = geodesic16(free, (0, 0), (r, c)) / math.hypot(r, c)
            assert 1.0 - 1e-12 <= ratio <= STRETCH16 + 1e-12
            worst = max(worst, ratio)
    assert worst > 1.02  # the bound on the stretch is nearly reached


def test_geodesic16_goes_around_walls_and_knight_moves_do_not_jump_corners() -> None:
    free = np.ones((5, 5), dtype=bool)
    free[:4, 2] = False  # a wall in column 2, open at the bottom row
    around = 2 * math.hypot(4, 2)  # down to the opening at (4, 2) and up again
    assert around <= geodesic16(free, (0, 0), (0, 4)) < 1.1 * around
    diag = np.zeros((2, 3), dtype=bool)
    diag[0, 0] = diag[1, 2] = True  # a knight move whose crossed cells are blocked
    assert geodesic16(diag, (0, 0), (1, 2)) == math.inf
    assert geodesic16(free, (0, 2), (4, 4)) == math.inf  # start cell blocked


def test_widest_level_is_the_bottleneck() -> None:
    values = np.array([[5.0, 5.0, 1.0, 5.0],
                       [5.0, 2.0, 0.5, 5.0],
                       [5.0, 5.0, 3.0, 5.0]])
    assert widest_level(values, (0, 0), (0, 3)) == 3.0  # the path through (2, 2)
    assert widest_level(values, (0, 0), (1, 1)) == 2.0
    cut = values.copy()
    cut[:, 2] = -1.0
    cut[1, 2] = 0.0
    assert widest_level(cut, (0, 0), (0, 3)) == 0.0


def test_open_space_bound_is_the_straight_line_and_the_endpoint_clearance(maps) -> None:
    prob = maps.make_problem_fn(maps.empty_map(40), (5.0, 8.0), (30.0, 20.0))
    b = lower_bound(prob)
    assert b.length == pytest.approx(math.dist((5, 8), (30, 20)))
    assert b.clearance == pytest.approx(min(prob.clearance((5, 8)), prob.clearance((30, 20))))
    assert b.objective == pytest.approx(0.002 * b.length + 7.65 / b.clearance)


def test_a_door_caps_the_clearance(maps) -> None:
    occ = maps.gap_map()
    occ[maps.GAP_ONE_Y, maps.GAP_WALL_X] = True  # only the 5-px gap (rows 26..30) is left
    prob = maps.make_problem_fn(occ, maps.GAP_START, maps.GAP_GOAL)
    b = lower_bound(prob)
    # the best path through the gap clears 3 px (wall pixels at rows 25 and 31)
    assert 3.0 <= b.clearance <= 3.0 + math.sqrt(0.5) + 1e-9
    assert b.length > math.dist(maps.GAP_START, maps.GAP_GOAL)  # it must bend to the gap


@pytest.mark.parametrize("kind", ["random60", "gap40"])
def test_no_path_beats_the_bound(kind, maps) -> None:
    if kind == "random60":
        prob = maps.make_problem_fn(maps.random_map(), maps.RANDOM_START, maps.RANDOM_GOAL)
    else:
        prob = maps.make_problem_fn(maps.gap_map(), maps.GAP_START, maps.GAP_GOAL)
    b = lower_bound(prob)
    pop = maps.population_fn(prob, 10, seed=3)
    for z in pop:
        tight, _ = BandPolish()(prob, z, np.random.default_rng(0))
        for ind in (z, tight):
            assert isinstance(ind, Individual)
            assert ind.length >= b.length - 1e-9
            assert ind.mindis <= b.clearance + 1e-9
            assert ind.objective >= b.objective


def test_cli_bound_prints_one_line_per_instance(capsys) -> None:
    assert main(["bound", "--instance", "D_MD", "B_HA"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [line.split(":")[0] for line in lines] == ["D_MD", "B_HA"]
    assert all("bound=" in line and "C*=" in line for line in lines)


@pytest.mark.parametrize("argv", [["bound"], ["bound", "--instance", "Z_ZZ"],
                                  ["bound", STREET, "--start", "15", "15"]])
def test_cli_bound_bad_input_is_one_line(argv, capsys) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err


def test_cli_bound_start_inside_an_obstacle_is_one_line(capsys) -> None:
    from habc_gym.grid.io import load_map

    ys, xs = load_map(STREET).occupied.nonzero()
    assert main(["bound", STREET, "--start", str(xs[0]), str(ys[0]), "--goal", "445", "455"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err and "start" in err
