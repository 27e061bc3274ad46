"""A sweep's output folder: ``sweep.json`` (refusing another spec's folder), ``cases.jsonl`` (read, repaired
after a kill, appended one whole line per case), atomic writes and the one-line error of a write that
fails (:class:`~mjatt.errors.OutputWriteError`)."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING

from mjatt.errors import OutputWriteError, ScenarioError
from mjatt.sweeps.spec import FORMAT

if TYPE_CHECKING:
    from mjatt.sweeps.spec import SweepSpec


def default_out_dir(spec_path: str | Path) -> Path:
    return Path("mjatt-sweeps") / Path(spec_path).stem


def read_cases(path: str | Path, repair: bool = False) -> dict[int, dict]:
    """The rows of a ``cases.jsonl`` by case index.  A last line cut short (the writer was killed
    mid-write) is dropped — and cut from the file when ``repair``; a bad line elsewhere is an error."""
    path = Path(path)
    rows: dict[int, dict] = {}
    if not path.exists():
        return rows
    data = path.read_bytes()
    lines = data.split(b"\n")
    tail = lines.pop()  # after the last newline: empty, or a record cut short by a kill
    offset = 0
    for n, line in enumerate(lines):
        if line.strip():
            try:
                row = json.loads(line)
                idx = int(row["case"])
            except (ValueError, KeyError, TypeError):
                raise ScenarioError(f"{path}: line {n + 1} is not a case record; the file was edited or damaged "
                                    "(delete that line, or the output folder)") from None
            rows.setdefault(idx, row)
        offset += len(line) + 1
    if tail.strip() and repair:
        with open(path, "r+b") as f:
            f.truncate(offset)
    return rows


def _os_reason(e: OSError) -> str:
    import errno

    known = {errno.ENOSPC: "the disk is full", errno.EFBIG: "the file size limit is reached",
             errno.EDQUOT: "the disk quota is exhausted"}
    return known.get(e.errno, e.strerror or str(e))


def _cut_back(fh, path: Path, whole: int) -> None:
    """After a failed append: drop the part of the line that reached the file (the file ends with whole
    lines, as a resume expects) and let the handle go without flushing it again."""
    try:
        fh.close()  # may write more of the failed line: the cut below comes after it
    except OSError:
        pass
    try:
        with open(path, "r+b") as f:
            f.truncate(whole)
    except OSError:  # cannot even truncate: read_cases(repair=True) drops a cut last line on resume
        pass


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename: the file is whole or unchanged."""
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise unwritable(path, e) from None


def unwritable(path: Path, e: OSError) -> OutputWriteError:
    """The one-line error of a file of the output folder that cannot be written."""
    return OutputWriteError(f"{path}: cannot write it: {_os_reason(e)}; every finished case is kept in "
                            f"{path.parent / 'cases.jsonl'} — run the same command again to write it once there is "
                            "space")


def open_out_dir(spec: SweepSpec, out: Path) -> None:
    """Check ``out`` against ``spec`` (resume only the same sweep) or start it with ``sweep.json``."""
    meta_path, cases_path = out / "sweep.json", out / "cases.jsonl"
    if meta_path.exists():
        try:
            meta = json.loads(meta_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as e:
            raise ScenarioError(f"{meta_path}: cannot read it ({e}); delete the output folder to start afresh") from None
        if meta.get("spec_hash") != spec.hash:
            old = meta.get("identity", {})
            new = spec.identity()
            changed = [k for k in new if k != "files" and json.dumps(old.get(k), sort_keys=True, default=str)
                       != json.dumps(new[k], sort_keys=True, default=str)]
            old_files = old.get("files") or {}
            changed += [f"file {p} ({'content changed' if p in old_files else 'new'})" for p, h in new["files"].items()
                        if old_files.get(p) != h]
            changed += [f"file {p} (no longer read)" for p in old_files if p not in new["files"]]
            raise ScenarioError(f"{out}: holds the cases of another sweep (spec hash {str(meta.get('spec_hash'))[:12]}, "
                                f"this spec {spec.hash[:12]}; changed: {', '.join(changed or ['format'])}); resuming needs "
                                "the same base, overrides, seed, dispersions and files: use another output folder or "
                                "delete this one")
        return
    if cases_path.exists() and cases_path.stat().st_size > 0:
        raise ScenarioError(f"{out}: has cases.jsonl but no sweep.json, so it cannot be checked against this spec; "
                            "use another output folder or delete this one")
    from mjatt import __version__

    meta = {"format": FORMAT, "spec_hash": spec.hash, "source": spec.source, "base": spec.base,
            "base_ref": spec.base_ref, "mjatt_version": __version__, "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "identity": spec.identity()}
    write_atomic(meta_path, json.dumps(meta, indent=2, allow_nan=True, default=str) + "\n")


class CasesLog:
    """``cases.jsonl`` open for appending: each case one whole line, flushed and fsynced as it finishes.  A
    write that fails cuts the partial line back off and raises :class:`OutputWriteError`."""

    def __init__(self, path: Path):
        self.path = path
        self.fh = open(path, "a", encoding="utf-8")  # noqa: SIM115  (closed by close())

    def append(self, row: dict, kept: int) -> None:
        """Write ``row``; ``kept``: how many cases the file holds before it (for the error line)."""
        fh, cases_path, i = self.fh, self.path, row["case"]
        line = json.dumps(row, allow_nan=False) + "\n"
        try:
            whole = fh.tell()
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
        except OSError as e:
            _cut_back(fh, cases_path, whole)
            raise OutputWriteError(f"{cases_path}: cannot write case {i}: {_os_reason(e)}; the "
                                   f"{kept} cases written before it are kept — run the same command again "
                                   "to go on once there is space") from None

    def close(self) -> None:
        self.fh.close()
