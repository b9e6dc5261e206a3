"""What the README says about the commands and the tables of a time response holds."""

import argparse
import re
from pathlib import Path

import pandas as pd
import pytest

from drivetrain.cli.main import COMMANDS, build_parser
from drivetrain.models import build_model
from drivetrain.simulation import TipIn, simulate

README = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
MODEL_OPTIONS = {"--model", "--vehicle", "--gear", "--set"}


def option_rows() -> dict[str, set[str]]:
    """Command -> the model options the README's table gives it."""
    rows = {}
    for line in README.splitlines():
        match = re.match(r"\| (`--[^|]*|none) \| (.*) \|$", line)
        if match:
            options = set(re.findall(r"`(--[a-z-]+)`", match.group(1)))
            for command in re.findall(r"`([a-z]+)`", re.sub(r"\([^)]*\)", "", match.group(2))):
                rows[command] = options
    return rows


def parser_options(command: str) -> set[str]:
    """The options of a command, and of its sub-commands (``export fmu``) where it has them."""
    parser = build_parser(command)
    todo = [parser._subparsers._group_actions[0].choices[command]]
    options = set()
    while todo:
        sub = todo.pop()
        for action in sub._actions:
            options.update(action.option_strings)
            if isinstance(action, argparse._SubParsersAction):
                todo.extend(action.choices.values())
    return options


def test_the_table_lists_every_command_once():
    assert sorted(option_rows()) == sorted(COMMANDS)


@pytest.mark.parametrize("command", list(COMMANDS))
def test_each_command_takes_the_model_options_the_readme_says(command):
    """Guards against "every command takes --vehicle, --gear and --set", which was not
    true of report, params and app."""
    said = option_rows()[command]
    assert parser_options(command) & MODEL_OPTIONS == said


def test_dataframe_and_csv_have_the_columns_the_readme_says(tmp_path):
    count_df = int(re.search(r"every signal: (\d+) columns with time_s", README).group(1))
    count_csv = int(re.search(r"the standard columns: (\d+) with time_s", README).group(1))
    model = build_model("clutch-driveshaft", vehicle="textbook", gear=1)
    result = simulate(model, TipIn(throttle=100, t_step=0.2), v0=5.0, t_end=0.5)
    df = result.to_dataframe()
    assert len(df.columns) == count_df
    assert set(df.columns) == {"time_s"} | {s.column for s in result.signals.values()}
    path = tmp_path / "tipin.csv"
    result.to_csv(path)
    assert len(pd.read_csv(path).columns) == count_csv
