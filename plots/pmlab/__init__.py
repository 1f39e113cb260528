"""pmlab's Python side: the experiments' driver, their figures and their
reports, one package (PYTHONPATH=plots; Debian's /usr/bin/python3, for its
matplotlib, numpy and scipy).

  run          the driver behind experiments/run (argparse)
  experiments  the registry: sweep experiments from experiments/*.toml,
               the others registered functions (runs/), found by name
  context      what an experiment runs in: the build, the temporary
               directory, subprocesses, sweeps and their shards
  runs/        the experiments that are not sweeps, a module a group
  figures/     plot functions found by experiment name, a module a group
  reports/     report.md's opening and sections by experiment name, a module a group
  paper        the paper's published numbers, once
  csvio        the one CSV reader (and the driver's CSV writers)
  markdown     tables and writing report.md
  knee         knee fitting (python3 -m pmlab.knee CSV --x X --y Y)
  cache        what the cache figures and report share
  accuracy     what the accuracy figure and report share
  describe     pmlab sweep --describe --json: the sweep kinds' parameters and roles
  pfm          reading PFM images
  bench        Figures 5-7 from pmlab-bench's JSON (python3 -m pmlab.bench)"""
