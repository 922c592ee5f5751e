"""Progress output: bars redraw in place on a terminal, only finished lines go into a pipe, and
--quiet prints nothing."""

from __future__ import annotations

import io
import time

from vpflip._progress import Progress


def test_bar_redraws_in_place_on_a_terminal_and_ends_with_done():
    buf = io.StringIO()
    p = Progress(stream=buf, tty=True)
    with p.bar("figures", 3) as b:
        for i in range(3):
            b.update(i + 1)
    out = buf.getvalue()
    assert out.count("\r\033[K") >= 2 and out.endswith("\n")
    assert "0/3" in out and "[########################] done" in out


def test_a_long_stage_keeps_its_elapsed_time_ticking_on_a_terminal():
    buf = io.StringIO()
    p = Progress(stream=buf, tty=True)
    with p.stage("solving"):
        time.sleep(1.6)
    assert buf.getvalue().count("0/1") >= 2  # the first draw and at least one tick


def test_a_pipe_gets_only_the_finished_lines():
    buf = io.StringIO()
    p = Progress(stream=buf)  # StringIO is not a terminal
    with p.bar("figures", 2) as b:
        b.update(1)
        b.update(2)
    p.note("a note")
    lines = buf.getvalue().splitlines()
    assert len(lines) == 2 and "done" in lines[0] and lines[1] == "a note"
    assert "\r" not in buf.getvalue()


def test_quiet_prints_nothing():
    buf = io.StringIO()
    p = Progress(stream=buf, quiet=True, tty=True)
    with p.stage("x"):
        pass
    with p.bar("y", 2) as b:
        b(1, 2)
    p.note("n")
    assert buf.getvalue() == ""
