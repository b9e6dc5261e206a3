"""Progress of long simulations on stderr: silent at first, then the time reached."""

import io

from drivetrain.cli.progress import SimulationProgress


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_nothing_is_shown_before_the_delay():
    stream = io.StringIO()
    progress = SimulationProgress("drivetrain simulate", 5.0, delay=3600.0, stream=stream)
    for t in (0.5, 1.0, 4.9):
        progress(t)
    progress.close()
    assert stream.getvalue() == ""


def test_a_log_gets_plain_lines_with_the_time_reached():
    stream = io.StringIO()
    progress = SimulationProgress("drivetrain simulate", 5.0, delay=0.0, stream=stream)
    progress(1.25)
    progress(1.30)  # within the 30 s between lines: not shown
    progress.close()
    lines = stream.getvalue().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("drivetrain simulate: t = 1.25 s of 5 s (25 %), ")


def test_a_terminal_gets_one_line_rewritten_and_cleared():
    stream = _Terminal()
    progress = SimulationProgress("drivetrain simulate", 2.0, delay=0.0, stream=stream)
    progress(1.0)
    progress.close()
    text = stream.getvalue()
    assert text.startswith("\rdrivetrain simulate: t = 1 s of 2 s (50 %)")
    assert "\n" not in text
    assert text.endswith("\r\033[K")
