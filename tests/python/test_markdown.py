"""Tables and report.md."""
from pmlab import markdown


def test_table():
    assert markdown.table(["a", "b"], [[1, "x"], [2.5, ""]]) == (
        "| a | b |\n|---|---|\n| 1 | x |\n| 2.5 |  |\n")


def test_fnum():
    assert markdown.fnum(0.000123456) == "0.000123"
    assert markdown.fnum("1234567") == "1.23e+06"
    assert markdown.fnum(2, 2) == "2"


def test_write_report_whole(tmp_path):
    markdown.write_report(str(tmp_path), ["# T\n", "text\n"])
    assert (tmp_path / "report.md").read_text() == "# T\n\ntext\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.md"]
