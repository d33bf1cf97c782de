"""The documentation: the README's size and commands, the site's pages, no machine paths, and the
tables rendered from the code (the env's spaces, the knobs) equal to what is committed."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from habc_gym.envs import tables
from habc_gym.envs.control import ACTION_SETS
from habc_gym.envs.habcga_env import HABCGAEnv
from habc_gym.envs.spaces import INSTANCE_FEATURES, POPULATION_FEATURES

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
README = REPO / "README.md"
#: The README's test command, which .ci/run runs verbatim.
TEST_COMMAND = 'python3 -m venv .venv && .venv/bin/pip install -q -e ".[test]" && .venv/bin/python -m pytest -q'
#: Absolute paths of a particular machine (a reader's machine has none of them).
MACHINE_PATH = re.compile(r"(?<![\w.])/(work|root|home|tmp|opt|mnt|Users|var/folders)/")


def pages() -> list[Path]:
    return sorted(DOCS.rglob("*.md"))


def test_readme_is_short_and_keeps_the_quick_start() -> None:
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    quick = text[text.index("## Quick start"):].split("```")[1]
    assert TEST_COMMAND in quick
    assert "habc-gym plan --instance A_MD --preset paper" in quick
    assert TEST_COMMAND in (REPO / ".ci" / "run").read_text(encoding="utf-8")


def test_the_pattern_sees_machine_paths() -> None:
    assert MACHINE_PATH.search("see /work/notes/paper.txt") and MACHINE_PATH.search("(/root/x)")
    assert not MACHINE_PATH.search("maps/README.md, ../other/notes.md, runs/readme/peers")


#: Files a clone does not have, which no page, module, config or test may send a reader to: the paper's
#: open points are settled on docs/paper.md, in the project's own words (the names are split so that
#: this file does not match itself).
OUTSIDE_FILES = ("SPEC" + ".md", ".." + "/shared")


def project_texts() -> list[Path]:
    found = [README, REPO / "pyproject.toml", REPO / "mkdocs.yml", *pages()]
    for folder in ("habc_gym", "tests", "scripts", "benchmarks", "agents", "configs", "maps"):
        found += [p for p in sorted((REPO / folder).rglob("*"))
                  if p.suffix in (".py", ".md", ".yml", ".yaml", ".toml", ".json") and "__pycache__" not in p.parts]
    return found


def test_no_file_sends_a_reader_outside_the_clone() -> None:
    hits = [f"{path.relative_to(REPO)}:{n}: {line.strip()}"
            for path in project_texts()
            for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
            if any(name in line for name in OUTSIDE_FILES)]
    assert not hits, "\n".join(hits)


@pytest.mark.parametrize("path", [README, REPO / "agents" / "README.md", REPO / "mkdocs.yml", *pages()],
                         ids=lambda p: str(p.relative_to(REPO)))
def test_no_machine_paths(path: Path) -> None:
    hits = [f"{path.relative_to(REPO)}:{n}: {line.strip()}"
            for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1) if MACHINE_PATH.search(line)]
    assert not hits, "\n".join(hits)


def nav_files(entries: list) -> list[str]:
    out: list[str] = []
    for entry in entries:
        value = next(iter(entry.values())) if isinstance(entry, dict) else entry
        out += nav_files(value) if isinstance(value, list) else [value]
    return out


def test_the_site_lists_every_page_and_has_them_all() -> None:
    config = yaml.safe_load((REPO / "mkdocs.yml").read_text(encoding="utf-8"))
    listed = nav_files(config["nav"])
    present = sorted(str(p.relative_to(DOCS)) for p in pages())
    assert sorted(listed) == present
    for name in ("getting-started.md", "cli.md", "python-api.md", "environment.md", "agents.md", "experiments.md",
                 "paper.md", "performance.md", "results.md"):
        assert name in listed
    assert "::: habc_gym.api.plan" in (DOCS / "python-api.md").read_text(encoding="utf-8")


def test_generated_tables_are_current() -> None:
    """A stale page: run ``python scripts/render_docs.py`` and commit the result."""
    stale = [str(p.relative_to(REPO)) for p in [*pages(), README]
             if tables.render_blocks(p.read_text(encoding="utf-8")) != p.read_text(encoding="utf-8")]
    assert not stale, f"stale generated tables in {stale}: run python scripts/render_docs.py"
    environment = (DOCS / "environment.md").read_text(encoding="utf-8")
    for name in ("action-space", "space-sizes", "observation-space"):
        assert f"<!-- generated: {name} -->" in environment
    assert "<!-- generated: knobs -->" in (DOCS / "settings.md").read_text(encoding="utf-8")
    fixed = len(POPULATION_FEATURES) + len(INSTANCE_FEATURES)
    assert f"`Box(low, high, ({fixed} + k,), float32)`" in environment
    assert f"``Box(low, high, ({fixed} + k,), float32)``" in (HABCGAEnv.__doc__ or "")


def test_render_blocks_fills_only_its_blocks() -> None:
    text = "before\n<!-- generated: space-sizes -->\nold\n<!-- end generated -->\nafter\n"
    out = tables.render_blocks(text)
    assert out.startswith("before\n<!-- generated: space-sizes -->\n\n| Action set |")
    assert out.endswith("|\n\n<!-- end generated -->\nafter\n") and "old" not in out
    assert tables.render_blocks(out) == out
    with pytest.raises(KeyError):
        tables.render_blocks("<!-- generated: nothing -->\n<!-- end generated -->")


def test_the_env_docstring_carries_the_rendered_tables() -> None:
    doc = HABCGAEnv.__doc__ or ""
    assert tables.action_table("    ", meaning=False) in doc
    assert tables.sizes_table("    ", parameters=False) in doc
    assert tables.observation_table("    ") in doc


def rows(table: str) -> list[list[str]]:
    return [[cell.strip() for cell in line.strip().strip("|").split("|")] for line in table.splitlines()[2:]]


@pytest.mark.parametrize("action_set", ACTION_SETS)
def test_the_tables_describe_the_env_as_built(action_set: str) -> None:
    env = HABCGAEnv(instances=["A_MD"], action_set=action_set)
    k, n = env.action_space.shape[0], env.observation_space.shape[0]
    size = {r[0]: r for r in rows(tables.sizes_table())}[f"`{action_set}`"]
    assert size[1] == ", ".join(f"`{p.name}`" for p in env.action_knobs)
    assert (int(size[2]), int(size[3])) == (k, n)
    actions = rows(tables.action_table())
    assert [r[1] for r in actions[:k]] == [f"`{p.name}`" for p in env.action_knobs]
    assert all(action_set in r[3].split(", ") for r in actions[:k])
    assert all(action_set not in r[3].split(", ") for r in actions[k:])
    observation = rows(tables.observation_table())
    fixed = [r[1].strip("`") for r in observation[:-1]]
    assert fixed == list(env.feature_names[: len(fixed)])
    assert [name.startswith("last_") for name in env.feature_names[len(fixed):]] == [True] * k
    low, high = env.observation_space.low, env.observation_space.high
    assert [r[3] for r in observation[:-1]] == [f"[{low[i]:g}, {high[i]:g}]" for i in range(len(fixed))]


def test_the_knob_table_lists_every_setting_with_its_presets() -> None:
    from habc_gym.config import PlannerConfig, preset

    knobs = {r[0].strip("`"): r for r in rows(tables.knob_table())}
    assert list(knobs) == list(PlannerConfig.keys())
    fast = preset("fast")
    per_generation = {p.name for p in HABCGAEnv(instances=["A_MD"], action_set="full").action_knobs}
    for name, row in knobs.items():
        differs = getattr(fast, name) != getattr(PlannerConfig(), name)
        assert (row[4] != "=") == differs, name
        assert (row[6] == "yes") == (name in per_generation), name


def test_every_relative_link_of_the_site_names_a_file_of_it() -> None:
    """What ``mkdocs build --strict`` checks, without the build: a page's relative link names a file
    under docs/ (a link out of it, to results/ say, is a 404 on the site). And .ci/run builds the
    site without ``--quiet``, which hides the warnings that ``--strict`` counts."""
    link = re.compile(r"\]\(([^)\s]+)\)")
    broken = []
    for page in pages():
        text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)  # code blocks aside
        for target in link.findall(text):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            path = (page.parent / target.split("#")[0]).resolve()
            if not (path.is_file() and path.is_relative_to(DOCS.resolve())):
                broken.append(f"{page.name}: {target}")
    assert broken == []
    build = [line for line in (REPO / ".ci" / "run").read_text(encoding="utf-8").splitlines() if "mkdocs build" in line]
    assert build and all("--strict" in line and "--quiet" not in line for line in build)
