"""The lower bound ``w1 L* + w2 / C*``: its grid parts, hand cases, and that no path beats it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from habc_gym.bound import cell_values, lower_bound
from habc_gym.cli import main
from habc_gym.geometry.grid_paths import STRETCH16, distances16, geodesic16, geodesic16_level, widest_level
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


def test_geodesic16_level_reports_the_neck_and_a_guide_only_speeds_it_up() -> None:
    values = np.full((9, 15), 5.0)
    values[:, 7] = 0.0  # a wall across the middle ...
    values[1, 7] = 2.0  # ... with a narrow door near the top
    values[7, 7] = 3.0  # and a wider one near the bottom
    start, goal = (1, 1), (1, 13)
    length, neck = geodesic16_level(values, 1.0, start, goal)
    assert length == pytest.approx(12.0) and neck == 2.0  # straight through the narrow door
    length3, neck3 = geodesic16_level(values, 2.5, start, goal)
    assert length3 > 12.0 and neck3 == 3.0  # the narrow door closed: round by the wide one
    assert geodesic16_level(values, 3.5, start, goal) == (math.inf, -math.inf)
    guide = distances16(values, 1.0, goal)
    assert guide[start] == pytest.approx(length)
    assert geodesic16_level(values, 2.5, start, goal, guide)[0] == pytest.approx(length3)
    rng = np.random.default_rng(1)
    for _ in range(5):
        field = rng.uniform(0, 4, (30, 30))
        field[0, 0] = field[-1, -1] = 4.0
        plain = geodesic16_level(field, 1.5, (0, 0), (29, 29))[0]
        guided = geodesic16_level(field, 1.5, (0, 0), (29, 29), distances16(field, 0.5, (29, 29)))[0]
        assert guided == pytest.approx(plain)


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
    assert b.clearance == 3.0
    assert b.grid_clearance == pytest.approx(3.0 + math.sqrt(0.5))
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


# -- the corridor bound ---------------------------------------------------------------------------
def _independent_lengths(centre: np.ndarray, levels, s_cell, g_cell) -> list[float]:
    """The 16-neighbourhood shortest cell path over ``centre >= v`` for each ``v``, by scipy's
    Dijkstra on an explicit graph (a second implementation of :func:`geodesic16`)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    h, w = centre.shape
    moves = [(dr, dc) for dr in range(-2, 3) for dc in range(-2, 3)
             if (dr, dc) != (0, 0) and math.gcd(abs(dr), abs(dc)) == 1]
    rr, cc = np.mgrid[0:h, 0:w]
    out = []
    for v in levels:
        free = centre >= v

        def open_at(r, c, free=free):
            inside = (r >= 0) & (r < h) & (c >= 0) & (c < w)
            return inside & free[np.clip(r, 0, h - 1), np.clip(c, 0, w - 1)]

        rows, cols, lens = [], [], []
        for dr, dc in moves:
            ok = free & open_at(rr + dr, cc + dc)
            if abs(dr) == 2:
                ok &= open_at(rr + dr // 2, cc) & open_at(rr + dr // 2, cc + dc)
            if abs(dc) == 2:
                ok &= open_at(rr, cc + dc // 2) & open_at(rr + dr, cc + dc // 2)
            rows.append((rr * w + cc)[ok])
            cols.append(((rr + dr) * w + cc + dc)[ok])
            lens.append(np.full(int(ok.sum()), math.hypot(dr, dc)))
        graph = coo_matrix((np.concatenate(lens), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(h * w, h * w)).tocsr()
        out.append(float(dijkstra(graph, indices=s_cell[0] * w + s_cell[1])[g_cell[0] * w + g_cell[1]]))
    return out


def _narrow_gap_or_wide_detour() -> np.ndarray:
    """90 x 120: a wall in columns 59-60 with a 3-row gap at rows 19-21 (on the straight line between
    the endpoints, clearance 2 px) and a 30-row opening at rows 50-79 (clearance 15 px)."""
    occ = np.zeros((90, 120), dtype=bool)
    occ[:, 59:61] = True
    occ[19:22, 59:61] = False
    occ[50:80, 59:61] = False
    return occ


def test_corridor_bound_equals_the_simple_one_where_the_ladder_cannot_help(maps) -> None:
    # open space: the straight line clears as much as the endpoints do
    prob = maps.make_problem_fn(maps.empty_map(40), (8.0, 10.0), (30.0, 24.0))
    b = lower_bound(prob)
    assert b.objective == b.simple
    assert (b.corridor_length, b.corridor_clearance) == (b.length, b.clearance)
    # a single door on the straight line: the line through its middle is the shortest path at
    # every level up to the door's clearance
    occ = maps.gap_map()
    occ[maps.GAP_ONE_Y, maps.GAP_WALL_X] = True
    row = sum(maps.GAP_FIVE_ROWS) / 2
    b = lower_bound(maps.make_problem_fn(occ, (5.0, row), (35.0, row)))
    assert b.clearance == 3.0  # the jambs at rows 25 and 31: exactly 3 px
    assert b.grid_clearance == pytest.approx(3.0 + math.sqrt(0.5))  # the cell centres' cap
    assert b.objective == b.simple


def test_corridor_bound_on_a_narrow_gap_against_a_wide_detour(maps) -> None:
    from habc_gym.bound import LADDER_RATIO
    from habc_gym.geometry.kernels import HALF_DIAG

    start, goal = (20.0, 20.0), (100.0, 20.0)
    prob = maps.make_problem_fn(_narrow_gap_or_wide_detour(), start, goal)
    b = lower_bound(prob)
    # the simple bound takes the gap's length and the opening's clearance
    assert b.length == pytest.approx(80.0)
    assert b.clearance == 15.5  # the opening's jambs at rows 49 and 80
    assert b.grid_clearance == pytest.approx(15.0 + HALF_DIAG)
    # independently: over the cells' values (their largest clearance), L(m) is constant for m in
    # (v_j, v_(j+1)] between distinct values v_j, so inf over m of w1 L(m) + w2 / m is taken at
    # the right ends (and at C* itself)
    cells = cell_values(prob, b.clearance)
    assert (cells <= prob.field.map_clearance + HALF_DIAG).all() and (cells >= prob.field.map_clearance).all()
    values = np.unique(cells[cells >= prob.min_clearance])
    values = np.append(values[values < b.clearance], b.clearance)
    grids = _independent_lengths(cells, values, prob.cell(prob.start), prob.cell(prob.goal))
    w1, w2 = prob.weights.length, prob.weights.safety
    exact, coarse = math.inf, math.inf
    for m, grid in zip(values, grids, strict=True):
        length = max(80.0, grid / STRETCH16)  # the endpoints sit on cell centres
        exact = min(exact, w1 * length + w2 / m)
        coarse = min(coarse, w1 * length + w2 / (LADDER_RATIO * m))
    assert coarse - 1e-9 <= b.objective <= exact + 1e-9
    # the gap (mindis <= 2) costs w2 / 2 = 3.8; the detour is much longer than 80 px
    assert b.corridor_length > 100.0
    assert b.objective > b.simple + 0.04


@pytest.mark.parametrize("kind", ["random60", "gap40", "detour"])
def test_corridor_bound_is_at_least_the_simple_one_and_no_path_beats_it(kind, maps) -> None:
    if kind == "random60":
        prob = maps.make_problem_fn(maps.random_map(), maps.RANDOM_START, maps.RANDOM_GOAL)
    elif kind == "gap40":
        prob = maps.make_problem_fn(maps.gap_map(), maps.GAP_START, maps.GAP_GOAL)
    else:
        prob = maps.make_problem_fn(_narrow_gap_or_wide_detour(), (20.0, 20.0), (100.0, 20.0))
    b = lower_bound(prob)
    assert b.objective >= b.simple
    assert lower_bound(prob, ratio=1.5).objective <= b.objective + 0.05  # a coarser ladder: lower, about
    for z in maps.population_fn(prob, 6, seed=5):
        tight, _ = BandPolish()(prob, z, np.random.default_rng(0))
        assert min(z.objective, tight.objective) >= b.objective


def test_cli_bound_prints_both_bounds(capsys) -> None:
    import json

    assert main(["bound", "--instance", "F_MD", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["objective"] >= out["simple"] > 0
    assert {"corridor_length", "corridor_clearance", "searches"} <= set(out)
    assert main(["bound", "--instance", "F_MD"]) == 0
    line = capsys.readouterr().out
    assert "bound=" in line and "simple=" in line


@pytest.mark.parametrize("kind", ["random60", "detour", "willow"])
def test_corridor_bound_is_the_least_term_over_its_whole_ladder(kind, maps) -> None:
    """Every level searched (no range left out, no neck used) gives the same minimum, to the tolerance."""
    from habc_gym.bound import TOLERANCE

    if kind == "random60":
        prob = maps.make_problem_fn(maps.random_map(), maps.RANDOM_START, maps.RANDOM_GOAL)
    elif kind == "detour":
        prob = maps.make_problem_fn(_narrow_gap_or_wide_detour(), (20.0, 20.0), (100.0, 20.0))
    else:
        from benchmarks.cases import case

        grid, start, goal = case("willow-w1")
        prob = maps.make_problem_fn(grid, start, goal)
    for ratio in (1.02, 1.1):
        b = lower_bound(prob, ratio=ratio)
        low, top = prob.min_clearance, b.clearance
        count = math.ceil(math.log(top / low) / math.log(ratio)) - 1
        ladder = [low * ratio**j for j in range(count)] + [top / ratio] + [top]
        s_cell, g_cell = prob.cell(prob.start), prob.cell(prob.goal)
        straight = math.dist(prob.start, prob.goal)
        offsets = math.dist(prob.start, s_cell[::-1]) + math.dist(prob.goal, g_cell[::-1])
        terms = []
        cells = cell_values(prob, b.clearance)
        for c, up in zip(ladder, ladder[1:], strict=False):
            grid_length, _ = geodesic16_level(cells, c, s_cell, g_cell)
            length = max(straight, grid_length / STRETCH16 - offsets)
            terms.append(prob.weights.length * length + prob.weights.safety / up)
        assert (1 - TOLERANCE) * min(terms) - 1e-12 <= b.objective <= min(terms) + 1e-12
        assert lower_bound(prob, ratio=ratio, tolerance=0.0).objective == pytest.approx(min(terms), rel=1e-12)
        assert b.searches < len(terms) or len(terms) <= 3


# -- the certificate ------------------------------------------------------------------------------
def test_plan_certify_adds_the_lower_bound_and_the_gap(maps) -> None:
    from habc_gym import plan
    from habc_gym.errors import InputError

    occ = maps.gap_map()
    plain = plan(occ, maps.GAP_START, maps.GAP_GOAL, generations=5, seed=1)
    assert plain.certificate is None and plain.lower_bound is None and plain.to_dict()["gap"] is None
    result = plan(occ, maps.GAP_START, maps.GAP_GOAL, generations=5, seed=1, certify=True)
    expected = lower_bound(maps.make_problem_fn(occ, maps.GAP_START, maps.GAP_GOAL)).objective
    assert result.lower_bound == expected <= result.objective
    assert result.gap == pytest.approx(result.objective / expected - 1.0, rel=1e-12) and result.gap >= 0
    assert result.certificate["seconds"] > 0 and result.certificate["bound"]["objective"] == expected
    # the same run otherwise: certifying comes after it and outside its budget
    assert result.objective == plain.objective and np.array_equal(result.path, plain.path)
    data = result.to_dict()
    assert data["lower_bound"] == expected and data["gap"] == result.gap
    with pytest.raises(InputError, match="certify"):
        plan(occ, maps.GAP_START, maps.GAP_GOAL, generations=5, certify="yes")


def test_cli_plan_certify_prints_and_writes_the_gap(tmp_path, capsys) -> None:
    import json

    out = tmp_path / "result.json"
    assert main(["plan", "--instance", "D_SD", "--generations", "3", "--certify", "--out", str(out)]) == 0
    line = capsys.readouterr().out
    data = json.loads(out.read_text())
    assert data["lower_bound"] <= data["objective"]
    assert data["gap"] == pytest.approx(data["objective"] / data["lower_bound"] - 1.0, rel=1e-12)
    assert f"lower_bound={data['lower_bound']:.4f}" in line and f"gap={100 * data['gap']:.2f}%" in line
    assert main(["plan", "--instance", "D_SD", "--generations", "3", "--out", str(out)]) == 0
    assert json.loads(out.read_text())["lower_bound"] is None


def test_cli_bound_prints_the_exact_neck_beside_the_cells(tmp_path, capsys) -> None:
    import json

    occ = np.zeros((41, 61), dtype=bool)
    occ[:, 30] = True
    occ[20, 30] = False  # a 1 px door
    file = tmp_path / "door.npy"
    np.save(file, occ)
    assert main(["bound", str(file), "--start", "10", "20", "--goal", "50", "20", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["clearance"] == 1.0 and out["grid_clearance"] == pytest.approx(1.0 + math.sqrt(0.5))
    assert main(["bound", str(file), "--start", "10", "20", "--goal", "50", "20"]) == 0
    assert "C*=1.000 (cells 1.707)" in capsys.readouterr().out


def test_a_capped_search_gives_a_lower_but_valid_bound(maps) -> None:
    from habc_gym.geometry.grid_paths import search16

    prob = maps.make_problem_fn(_narrow_gap_or_wide_detour(), (20.0, 20.0), (100.0, 20.0))
    full = lower_bound(prob)
    assert full.complete
    capped = lower_bound(prob, work=0.01)  # about 100 expanded cells in all
    assert not capped.complete and capped.expanded <= 0.01 * 90 * 120 + 1
    assert capped.objective <= full.objective
    for z in maps.population_fn(prob, 4, seed=2):
        assert z.objective >= capped.objective
    # a search cut short reports a key of its frontier: never above the shortest length
    cells = cell_values(prob, full.clearance)
    s_cell, g_cell = prob.cell(prob.start), prob.cell(prob.goal)
    exact, _, used, done = search16(cells, 2.5, s_cell, g_cell)
    assert done and used > 50
    for limit in (1, 10, 50, used - 1):
        cut, neck, spent, finished = search16(cells, 2.5, s_cell, g_cell, limit=limit)
        assert not finished and spent == limit and neck == -math.inf
        assert cut <= exact
