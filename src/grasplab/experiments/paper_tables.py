"""The papers' tables again (issue 13): one row per paper experiment, one column per
split x realism cell, every number read from a committed result file.

    grasplab paper-tables                   # print the tables
    grasplab paper-tables --write docs/results.md   # rewrite the marked block there

A cell is a result file and, where one file holds several variants, the condition
values its trials must have (``neat-generalization`` runs with and without the box in
one file). A missing file is shown as "not run", never as a number. Each cell names its
file, its MuJoCo version and the git commit it was made at, so a number made before a
brain changed can be told from one made after.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from grasplab.atomic import write_text_atomic
from grasplab.errors import ResultFileError
from grasplab.experiments.schema import load_result, wilson_interval

CELLS = ("ideal / paper grid", "ideal / test", "paper realism / paper grid", "paper realism / test")
BEGIN, END = "<!-- paper-tables:begin -->", "<!-- paper-tables:end -->"


@dataclass(frozen=True)
class Cell:
    path: str  # relative to the project root
    where: dict[str, Any] = field(default_factory=dict)  # condition values a trial must have


@dataclass(frozen=True)
class Row:
    experiment: str
    paper_figure: str  # the paper's own (real-robot or its reported) success rate
    cells: tuple[Cell | None, Cell | None, Cell | None, Cell | None]


def _four(stem: str, where: dict[str, Any] | None = None) -> tuple[Cell | None, ...]:
    """The four cells of a row: results/honest/STEM-REALISM-SPLIT.json. (The paper-grid
    reproduction files of earlier sessions, results/STEM.json, predate the commit record
    and MuJoCo 4.1.0; the brains' own documents quote them.)"""
    w = where or {}
    cells = (("ideal", "paper"), ("ideal", "test"), ("paper", "paper"), ("paper", "test"))  # as CELLS
    return tuple(Cell(f"results/honest/{stem}-{realism}-{split}.json", w) for realism, split in cells)


TABLES: dict[str, tuple[Row, ...]] = {
    "Paper 000 (neural dynamics, LWR4 + SDH)": (
        Row("dft-plain", "92 %", _four("dft-plain")),
        Row("dft-shift", "87.5 %", _four("dft-shift")),
        Row("dft-rotate", "83.3 %", _four("dft-rotate")),
    ),
    # Table II gives one rate per object (no total, no table-clearing rate).
    "Paper 001 (demonstrations, UR5e + 2F-85)": (
        *(Row(f"lfd-grasping, {obj}", figure,
              _four("lfd-grasping", {"object": obj}))
          for obj, figure in (("ycb-mug", "92.9 %"), ("ycb-cracker-box", "92.9 %"),
                              ("ycb-bowl", "58.9 %"), ("ycb-bleach-bottle", "42.9 %"))),
        Row("lfd-grasping, all four", "71.9 % (mean of Table II)",
            _four("lfd-grasping")),
        Row("lfd-clear-table (tables cleared)", "no figure",
            _four("lfd-clear-table")),
    ),
    "Paper 002 (neuroevolution, Meka hand)": (
        Row("neat-generalization, box", "81.9 % (Table 1)",
            _four("neat-generalization-box", {"bbox": True})),
        Row("neat-generalization, no box (click)", "66.4 % (Table 1)",
            _four("neat-generalization-click", {"bbox": False})),
    ),
}


@dataclass(frozen=True)
class CellValue:
    successes: int
    n: int
    failures: dict[str, int]
    note: str  # file, MuJoCo version, commit


def cell_value(root: Path, cell: Cell) -> CellValue | None:
    """The cell's numbers, or None when its file does not exist (yet)."""
    path = root / cell.path
    if not path.exists():
        return None
    result = load_result(path)
    trials = [t for t in result.trials
              if all(t.condition.get(k) == v for k, v in cell.where.items())]
    if not trials:
        raise ResultFileError(f"{path}: no trial has {cell.where}")
    failures = Counter(t.failure.value for t in trials if t.failure is not None)
    versions = result.versions or {}
    commit = (versions.get("git_commit") or "")[:8] or "commit not recorded"
    dirty = " (dirty)" if versions.get("git_dirty") else ""
    options = result.config.get("options", {})
    shown = ", ".join(f"{k}={v}" for k, v in sorted(options.items())
                      if k not in ("split", "realism", "models", "video"))
    note = (f"`{cell.path}` (split {options.get('split', 'paper')}, "
            f"{'options ' + shown + ', ' if shown else ''}"
            f"MuJoCo {versions.get('mujoco', '?')}, {commit}{dirty})")
    return CellValue(sum(t.success for t in trials), len(trials), dict(failures), note)


def _format(value: CellValue | None) -> str:
    if value is None:
        return "not run"
    low, high = wilson_interval(value.successes, value.n)
    text = (f"{value.successes}/{value.n} = {100 * value.successes / value.n:.1f} % "
            f"({100 * low:.1f}–{100 * high:.1f})")
    if value.failures:
        text += "; " + ", ".join(f"{k} {v}" for k, v in sorted(value.failures.items(),
                                                                key=lambda kv: -kv[1]))
    return text


def render(root: str | Path = ".") -> str:
    """Every table, as Markdown, with the files behind each cell listed under it."""
    root = Path(root)
    out: list[str] = []
    for title, rows in TABLES.items():
        out += [f"#### {title}", "", "| experiment | paper | " + " | ".join(CELLS) + " |",
                "|---|---|" + "---|" * len(CELLS)]
        notes: dict[str, list[str]] = {}  # file note -> the cells it fills
        for row in rows:
            values = [cell_value(root, c) if c else None for c in row.cells]
            out.append(f"| {row.experiment} | {row.paper_figure} | "
                       + " | ".join(_format(v) for v in values) + " |")
            for cell, v in zip(CELLS, values):
                if v is not None:
                    notes.setdefault(v.note, []).append(cell)
        out += ["", "Files:", *(f"- {note}: {', '.join(dict.fromkeys(cells))}"
                                for note, cells in notes.items()), ""]
    return "\n".join(out).rstrip() + "\n"


def write_into(document: str | Path, root: str | Path = ".") -> Path:
    """Replace the text between the BEGIN and END markers of ``document``."""
    document = Path(document)
    text = document.read_text(encoding="utf-8")
    if text.count(BEGIN) != 1 or text.count(END) != 1 or text.index(BEGIN) > text.index(END):
        raise ResultFileError(f"{document} needs one {BEGIN} line followed by one {END} line")
    head, rest = text.split(BEGIN)
    _, tail = rest.split(END)
    write_text_atomic(document, f"{head}{BEGIN}\n{render(root)}{END}{tail}")
    return document
