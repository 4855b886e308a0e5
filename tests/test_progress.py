"""The progress line of long jobs (ae2ctl.core.progress): off a terminal, a line at each tenth and at the end."""

from ae2ctl.core.progress import Progress


def test_a_job_off_a_terminal_prints_a_line_at_each_tenth_and_at_the_end(capsys):
    progress = Progress(20, "landings")
    for i in range(20):
        progress.advance(success=i % 4 != 0)
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert out == "" and len(lines) == 10  # every 2nd of 20
    assert lines[-1].startswith("[########################] 20/20 landings, 15 within the criteria (75 %)")


def test_an_uncounted_job_and_a_disabled_one():
    import contextlib
    import io
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        Progress(1, "runs of ae2ctl land", counted_as=None).advance()
        Progress(5, enabled=False).advance(True)
    assert err.getvalue().splitlines() == ["[########################] 1/1 runs of ae2ctl land, 0 s left"]
