"""Monte Carlo sweeps — the public API, re-exported from :mod:`mjatt.sweeps`.

The sweep file format (keys, dispersions, seeds, the success criterion, the output folder, backends,
faults) is documented once, in the docstring of :mod:`mjatt.sweeps`; each of its modules holds one concern.
"""

from __future__ import annotations

from mjatt.sweeps.backends import BACKENDS
from mjatt.sweeps.criterion import Criterion, parse_criterion
from mjatt.sweeps.run import run_case, run_sweep
from mjatt.sweeps.spec import Case, SweepSpec, load_sweep, rerun_command, sweep_from_dict
from mjatt.sweeps.store import default_out_dir, read_cases
from mjatt.sweeps.summary import format_summary

__all__ = ["BACKENDS", "Case", "Criterion", "SweepSpec", "default_out_dir", "format_summary", "load_sweep",
           "parse_criterion", "read_cases", "rerun_command", "run_case", "run_sweep", "sweep_from_dict"]
