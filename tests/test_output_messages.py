"""What a command says about the folders it writes into: earlier output once, never its own output of this run
(the demo said "replacing damperlab's earlier output" into a fresh folder, and listed every file on a re-run)."""
from __future__ import annotations

from damperlab.outputs import check_output_folder, command_session, write_text


def _said(fn) -> list[str]:
    said: list[str] = []
    with command_session("demo", say=said.append):
        fn()
    return said


def test_a_fresh_folder_is_written_without_a_replacing_line(tmp_path):
    d = tmp_path / "report"

    def run():
        check_output_folder(d)
        write_text(d / "index.html", "<html>damperlab</html>\n")
        (d / "lab.db").write_bytes(b"SQLite format 3\0")   # a file the run writes by other means (SQLAlchemy)
        check_output_folder(d)                            # a section asks for the folder again
        check_output_folder(d / "runs")
    assert _said(run) == []


def test_a_rerun_says_replacing_once_for_the_folder_not_per_file(tmp_path):
    d = tmp_path / "report"

    def run():
        check_output_folder(d)
        for name in ("index.html", "a.png.txt", "b.csv"):
            write_text(d / name, "written by damperlab\n")
    _said(run)
    again = _said(run)
    assert len(again) == 1 and "replacing damperlab's earlier output in" in again[0], again
