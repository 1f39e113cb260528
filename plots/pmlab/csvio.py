"""The one CSV reader (a pmlab sweep's CSV, a reference's, the driver's
own), and the two ways the driver writes CSVs."""
import csv
import os


def number(text):
    """A cell: None when empty, a float when it reads as one, else the text."""
    if text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return text


def read(path, numbers=True):
    """One dict a row, keyed by the header. numbers: cells as number() makes
    them; else the text as written."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if numbers:
        rows = [{k: number(v) for k, v in row.items()} for row in rows]
    return rows


def group(rows, key):
    """Rows by the value of one column, in first-seen order."""
    out = {}
    for r in rows:
        out.setdefault(r[key], []).append(r)
    return out


def cell(v):
    """A value as the driver's own CSVs write it: floats to 6 significant digits."""
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def write_table(path, header, rows):
    """A CSV of the driver's own (header, then rows of values as cell()
    writes them), whole or not at all."""
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(",".join(header) + "\n")
        for row in rows:
            f.write(",".join(cell(v) for v in row) + "\n")
    os.replace(tmp, path)


def write_dicts(path, fields, rows):
    """Rows read by read(numbers=False), passed through as the csv module
    writes them, whole or not at all."""
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fields)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)
