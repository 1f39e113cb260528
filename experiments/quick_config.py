#!/usr/bin/python3
"""Writes a smaller copy of a sweep config for `experiments/run --quick`:
the same experiment at sizes that run in seconds. Usage:
  quick_config.py IN.toml OUT.toml"""
import sys
import tomllib

# Per experiment: table -> key -> value (a list is an axis).
QUICK = {
    "fig5": {"build": {"points": [1000, 3162, 10000, 31623, 100000]}, "": {"repetitions": 3}},
    "fig6": {"build": {"points": [1000, 10000, 100000]}, "fixed": {"queries": 200}},
    "fig7": {"fixed": {"points": 100000, "queries": 500}, "build": {"maps": [1, 10, 100]},
             "": {"repetitions": 3}},
    "fig8": {"fixed": {"photons": 20000, "queries": 200}, "build": {"scene": ["room"]},
             "": {"repetitions": 2}},
    "backends": {"fixed": {"photons": 20000, "queries": 200}, "": {"repetitions": 2}},
    "threads": {"fixed": {"photons": 100000, "queries": 200}, "": {"repetitions": 3}},
    "cache_knee": {"build": {"points": [1000000, 316228, 100000, 31623, 10000, 3162, 1000]},
                   "fixed": {"queries": 200}, "": {"repetitions": 3}},
    "cache_locality": {"build": {"points": [1000000, 100000, 10000]}, "fixed": {"queries": 200},
                       "": {"repetitions": 3}},
    "cache_sim": {"build": {"index": ["jensen:record=40", "jensen:record=16"],
                            "llc": [262144, 1048576, 4194304],
                            "points": [1000, 3162, 10000, 31623, 100000, 316228]}},
    "cache_split": {"fixed": {"points": 100000}, "build": {"llc": [262144, 1048576, 4194304],
                                                           "maps": [1, 10, 100]}},
    "cache_split_time": {"fixed": {"points": 100000, "queries": 500}, "build": {"maps": [1, 10, 100]},
                         "": {"repetitions": 3}},
}


def value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r}")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1], "rb") as f:
        config = tomllib.load(f)
    for table, keys in QUICK.get(config.get("name"), {}).items():
        target = config if table == "" else config.setdefault(table, {})
        for key, v in keys.items():
            # A key lives in one table only: drop it from the others first.
            for other in ("fixed", "build", "query"):
                if other != table and key in config.get(other, {}):
                    del config[other][key]
            target[key] = v
    lines = [f"{k} = {value(v)}" for k, v in config.items() if not isinstance(v, dict)]
    for table in ("fixed", "build", "query"):
        if config.get(table):
            lines += ["", f"[{table}]"] + [f"{k} = {value(v)}" for k, v in config[table].items()]
    with open(sys.argv[2], "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
