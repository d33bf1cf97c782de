"""``habc_gym.rl.args``: the scripts' one integer type, output folders and ``key:value`` tokens."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from habc_gym.errors import InputError
from habc_gym.rl.args import ArgParser, int_at_least, next_folder, parse_kwargs_tokens, run_main
from habc_gym.rl.evaluate import build_parser as evaluate_parser
from habc_gym.rl.train import build_parser as train_parser


@given(st.integers(min_value=-10**40, max_value=10**40), st.integers(min_value=-5, max_value=5))
def test_digits_and_whole_scientific_notation_read_exactly(value: int, low: int) -> None:
    parse = int_at_least(low)
    mantissa, exponent = value, 0
    while mantissa and mantissa % 10 == 0:
        mantissa, exponent = mantissa // 10, exponent + 1
    for text in (str(value), f"{mantissa}e{exponent}", f"{mantissa}E+{exponent}"):
        if value >= low:
            assert parse(text) == value
        else:
            with pytest.raises(argparse.ArgumentTypeError, match=f"expected an integer >= {low}"):
                parse(text)


@pytest.mark.parametrize("text", ["1.5", "10.0", "1e-1", "2.55e1", "inf", "1e400000000000", "nan", "ten", "", "0x10"])
def test_anything_but_a_whole_number_is_refused(text: str) -> None:
    with pytest.raises(argparse.ArgumentTypeError, match=repr(text)):
        int_at_least(0)(text)


def test_both_scripts_read_integers_alike() -> None:
    """The two parsers share the type: ``1e4`` and ``10_000`` mean 10000 in both, ``1.5`` is an error in both."""
    train_args = train_parser().parse_args(["-n", "1e4", "--eval-episodes", "2.5e1"])
    eval_args = evaluate_parser().parse_args(["--seeds", "1e1", "--generations", "10_000"])
    assert (train_args.n_timesteps, train_args.eval_episodes) == (10_000, 25)
    assert (eval_args.seeds, eval_args.generations) == (10, 10_000)
    for parser, flag in ((train_parser(), "-n"), (evaluate_parser(), "--seeds")):
        with pytest.raises(InputError, match="'1.5': expected an integer >= 1"):
            parser.parse_args([flag, "1.5"])


def test_next_folder_counts_past_the_largest_taken(tmp_path: Path) -> None:
    assert next_folder(tmp_path / "eval") == tmp_path / "eval" / "1"
    (tmp_path / "eval" / "7").mkdir()
    (tmp_path / "eval" / "notes").mkdir()
    assert next_folder(tmp_path / "eval") == tmp_path / "eval" / "8"
    runs = tmp_path / "ppo"
    (runs / "HABCGA-v0_3").mkdir(parents=True)
    (runs / "Other-v0_9").mkdir()
    assert next_folder(runs, prefix="HABCGA-v0_") == runs / "HABCGA-v0_4"
    assert (runs / "HABCGA-v0_4").is_dir()


def test_kwargs_tokens_merge_mappings_and_pairs() -> None:
    got = parse_kwargs_tokens(["{instances: [B_HA], generations: 8}", "reward:final", "n_steps:64"], "--x")
    assert got == {"instances": ["B_HA"], "generations": 8, "reward": "final", "n_steps": 64}
    with pytest.raises(InputError, match="--x '42': expected a YAML mapping"):
        parse_kwargs_tokens(["42"], "--x")


def test_run_main_turns_an_input_error_into_one_line(capsys: pytest.CaptureFixture) -> None:
    def body(argv: list[str]) -> int:
        ArgParser(prog="demo").parse_args(argv)
        return 0

    assert run_main(body, ["--bogus"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: demo: unrecognized arguments: --bogus")
