"""The one CSV reader and the driver's writers."""
from pmlab import csvio


def write(tmp_path, text):
    p = tmp_path / "t.csv"
    p.write_text(text)
    return str(p)


def test_read_numbers_empty_cells_and_text(tmp_path):
    rows = csvio.read(write(tmp_path, "a,b,c\n1,,x\n2.5,3,jensen:record=40\n"))
    assert rows == [{"a": 1.0, "b": None, "c": "x"}, {"a": 2.5, "b": 3.0, "c": "jensen:record=40"}]


def test_read_as_written(tmp_path):
    rows = csvio.read(write(tmp_path, "a,b\n1,\n"), numbers=False)
    assert rows == [{"a": "1", "b": ""}]


def test_group_keeps_first_seen_order():
    rows = [{"i": "b", "v": 1}, {"i": "a", "v": 2}, {"i": "b", "v": 3}]
    assert list(csvio.group(rows, "i")) == ["b", "a"]
    assert [r["v"] for r in csvio.group(rows, "i")["b"]] == [1, 3]


def test_write_table_formats_floats_to_six_digits(tmp_path):
    p = str(tmp_path / "o.csv")
    csvio.write_table(p, ["mode", "n", "t"], [["single", 20000, 0.123456789], ["x", 1, None]])
    assert open(p).read() == "mode,n,t\nsingle,20000,0.123457\nx,1,None\n"
    assert list(tmp_path.iterdir()) == [tmp_path / "o.csv"]  # no temporary left


def test_write_dicts_round_trips(tmp_path):
    src = write(tmp_path, "x,y\n1,a b\n2,\"c,d\"\n")
    rows = csvio.read(src, numbers=False)
    out = str(tmp_path / "o.csv")
    csvio.write_dicts(out, ["x", "y"], rows)
    assert csvio.read(out, numbers=False) == rows
