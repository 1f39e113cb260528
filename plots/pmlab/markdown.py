"""What the reports share: a Markdown table, numbers as the tables print
them, and writing report.md whole or not at all."""
import os


def table(header, body):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in body]
    return "\n".join(lines) + "\n"


def fnum(v, digits=3):
    return f"{float(v):.{digits}g}"


def write_report(d, parts):
    """DIR/report.md: the parts, one after another on their own lines."""
    tmp = os.path.join(d, "report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(parts))
    os.replace(tmp, os.path.join(d, "report.md"))
