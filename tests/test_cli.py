"""The `mogaslam` command line without a service: version, help on every argument, and input refused in one line
(the commands that talk to a running study: tests/test_reports.py)."""

from __future__ import annotations

import argparse

import cv2
import numpy as np
import pytest

from mogaslam.cli import build_parser, main
from mogaslam.commands_service import EXAMPLES


def _every_parser(parser: argparse.ArgumentParser):
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                yield from _every_parser(child)


def test_every_argument_of_every_command_has_help():
    undocumented = [
        f"{p.prog}: {a.dest}"
        for p in _every_parser(build_parser())
        for a in p._actions
        if not isinstance(a, argparse._HelpAction | argparse._SubParsersAction) and not a.help
    ]
    assert undocumented == []


def test_version_and_the_api_default_says_where_it_comes_from(monkeypatch, capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.startswith("mogaslam 0.")
    monkeypatch.setenv("MOGASLAM_API", "http://lab-server:8000")
    submit = next(p for p in _every_parser(build_parser()) if p.prog.endswith(" submit"))
    assert "http://lab-server:8000, $MOGASLAM_API" in " ".join(submit.format_help().split())


def test_run_refuses_parameters_a_study_would_refuse(tmp_path, capsys):
    for param, message in (
        ("Vis/MinInliers=-3", "lies outside [10, 20]"),
        ("Kp/MaxDepth=11", "lies outside [0, 10]"),
        ("Vis/MinInliers=12.5", "whole number"),
        ("Nope/Param=1", "unknown RTAB-Map parameter"),
        ("Mem/STMSize=inf", "finite int"),
    ):
        assert main(["run", "--param", param, "--out", str(tmp_path / "never")]) == 2
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "never").exists()


def test_metrics_refuses_a_colour_picture_and_a_resolution_of_zero(tmp_path, capsys):
    picture = np.full((40, 60, 3), 205, np.uint8)
    picture[10:20, 10:50] = (0, 0, 255)  # a red path, as a run's annotated map.png draws it
    cv2.imwrite(str(tmp_path / "map.png"), picture)
    assert main(["metrics", str(tmp_path / "map.png")]) == 2
    assert "a colour picture" in capsys.readouterr().err
    grey = np.full((40, 60), 254, np.uint8)
    cv2.imwrite(str(tmp_path / "grey.png"), grey)
    assert main(["metrics", str(tmp_path / "grey.png")]) == 0
    capsys.readouterr()
    for resolution in ("0", "-1", "nan"):
        with pytest.raises(SystemExit) as refused:  # argparse's usage line and the reason
            main(["metrics", str(tmp_path / "grey.png"), "--resolution", resolution])
        err = capsys.readouterr().err
        assert refused.value.code == 2 and "positive number of metres" in err and "Traceback" not in err


def test_submit_says_how_big_a_study_is_before_it_sends_it(capsys):
    unreachable = "http://127.0.0.1:9"  # nothing listens: the size is printed first, then one line of error
    assert main(["submit", str(EXAMPLES / "setup3_dr.yaml"), "--api", unreachable, "--wait-for-api", "0"]) == 2
    captured = capsys.readouterr()
    assert "35,000 evaluations" in captured.out and "a long study" in captured.out
    assert "no mogaslam API answers" in captured.err and "Traceback" not in captured.err
    main(["submit", str(EXAMPLES / "demo.yaml"), "--api", unreachable])
    assert "1,200 evaluations" in capsys.readouterr().out
