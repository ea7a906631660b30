"""Library messages go through `logging`; the CLI decides once what is shown (warning, -v: info)."""

from __future__ import annotations

import logging
from collections.abc import Iterator

import pytest

from bt_robot import cli
from bt_robot.world.sim import warn_settle_drift


@pytest.fixture
def bt_logger() -> Iterator[logging.Logger]:
    """The `bt_robot` logger, put back as it was (level, handlers) after the test."""
    logger = logging.getLogger("bt_robot")
    level, handlers = logger.level, list(logger.handlers)
    yield logger
    logger.setLevel(level)
    logger.handlers[:] = handlers


def test_settle_drift_is_a_warning_of_the_world_logger(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING, logger="bt_robot.world.sim"):
        bad = warn_settle_drift({"mug_1": 0.2, "book_1": 0.01})
    assert bad == {"mug_1": 0.2}
    [rec] = [r for r in caplog.records if r.name == "bt_robot.world.sim"]
    assert rec.levelno == logging.WARNING and "mug_1" in rec.getMessage() and "book_1" not in rec.getMessage()


def test_no_drift_no_message(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.DEBUG, logger="bt_robot.world.sim"):
        assert warn_settle_drift({"mug_1": 0.01}) == {}
    assert not [r for r in caplog.records if r.name == "bt_robot.world.sim"]


@pytest.mark.parametrize("argv, level", [([], logging.WARNING), (["-v"], logging.INFO), (["--verbose"], logging.INFO),
                                         (["--log-level", "debug", "-v"], logging.DEBUG),
                                         (["--log-level", "error"], logging.ERROR)])
def test_the_cli_sets_the_level_once(bt_logger: logging.Logger, capsys: pytest.CaptureFixture[str],
                                     argv: list[str], level: int) -> None:
    assert cli.main(argv) == 0  # no command: the help, after logging is set up
    assert bt_logger.level == level
    assert cli.main(argv) == 0
    assert sum(getattr(h, "_bt_robot_cli", False) for h in bt_logger.handlers) == 1  # one handler, however often


def test_a_library_warning_reaches_stderr_and_info_only_with_v(bt_logger: logging.Logger,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    bt_logger.handlers[:] = [h for h in bt_logger.handlers if not getattr(h, "_bt_robot_cli", False)]
    cli.main([])
    logging.getLogger("bt_robot.world.sim").info("an info line")
    warn_settle_drift({"mug_1": 0.2})
    err = capsys.readouterr().err
    assert "bt-robot: bt_robot.world.sim: objects moved while settling: {'mug_1': 0.2}" in err
    assert "an info line" not in err
    bt_logger.handlers[:] = [h for h in bt_logger.handlers if not getattr(h, "_bt_robot_cli", False)]
    cli.main(["-v"])
    logging.getLogger("bt_robot.world.sim").info("an info line")
    assert "an info line" in capsys.readouterr().err
