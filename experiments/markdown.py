"""What the reports share: a Markdown table, and writing report.md from
the sections whose CSV is in the folder (whole, or not at all)."""
import os


def table(header, body):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in body]
    return "\n".join(lines) + "\n"


def write_report(d, head, sections):
    """head: the opening parts; sections: [(csv name, section(d) -> text)],
    each written when DIR has its CSV."""
    parts = list(head)
    for name, section in sections:
        if os.path.exists(os.path.join(d, name)):
            parts.append(section(d))
    tmp = os.path.join(d, "report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(parts))
    os.replace(tmp, os.path.join(d, "report.md"))
