"""The shared progress display: plain lines off a terminal, nothing when quiet."""

from aircraftverse._progress import ProgressBar


def test_plain_lines_every_step_and_at_the_end(capsys):
    bar = ProgressBar(7, "design", every=3, line=lambda done, total, s: f"{done}/{total}")
    for _ in range(7):
        bar.update(1, postfix="ignored off a terminal")
    bar.close()
    assert capsys.readouterr().err.splitlines() == ["3/7", "6/7", "7/7"]


def test_quiet_and_lineless_bars_print_nothing(capsys):
    with ProgressBar(5, "design", quiet=True, every=1, line=lambda *a: "x") as bar:
        bar.update(5)
    with ProgressBar(5, "design", every=1) as bar:
        bar.update(5)
    assert capsys.readouterr().err == ""


def test_counts_batches():
    bar = ProgressBar(10, "design", quiet=True)
    bar.update(4)
    bar.update(6)
    assert bar.done == 10 and bar.elapsed_s >= 0
