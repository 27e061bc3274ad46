"""The small descriptor each paper folder declares: its CLI name, the paper, a title, and where its run
and format functions live (imported only when the study is run, so ``mjatt --help`` stays cheap)."""

from __future__ import annotations

import importlib
from dataclasses import dataclass

__all__ = ["StudyInfo"]


@dataclass(frozen=True)
class StudyInfo:
    name: str  # `mjatt compare <name>`
    paper: str  # the paper number, e.g. "000"
    title: str
    module: str  # the module holding the run and format functions
    run_function: str  # run(out_dir, record=..., progress=..., ...) -> JSON-serialisable dict
    format_function: str  # format(result) -> text for a terminal
    aliases: tuple[str, ...] = ()

    def _get(self, name: str):
        return getattr(importlib.import_module(self.module), name)

    def run(self, out_dir, **kwargs) -> dict:
        return self._get(self.run_function)(out_dir, **kwargs)

    def format(self, result: dict) -> str:
        return self._get(self.format_function)(result)
