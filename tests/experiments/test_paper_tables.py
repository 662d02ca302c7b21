"""`grasplab paper-tables`: the papers' tables from result files, quoted into a document."""

from __future__ import annotations

from pathlib import Path

import pytest

from grasplab.errors import ResultFileError
from grasplab.experiments.paper_tables import BEGIN, END, render, write_into
from grasplab.experiments.schema import ResultFile, summarize, write_result
from grasplab.tasks.result import FailureKind, TrialResult


def _result(root: Path, rel: str, outcomes: list[tuple[dict, bool]], options: dict) -> None:
    trials = [TrialResult(trial_id=f"t{i}", seed=i, success=ok,
                          failure=None if ok else FailureKind.COLLISION, condition=c)
              for i, (c, ok) in enumerate(outcomes)]
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    write_result(ResultFile(experiment="x", description="", seed=0, created="", wall_time=0.0,
                            config={"trials": len(trials), "seed": 0, "options": options},
                            versions={"mujoco": "4.1.0", "git_commit": "0123456789abcdef",
                                      "git_dirty": False},
                            trials=trials, summary=summarize(trials, [])), path)


def test_cells_come_from_their_files_and_a_missing_file_is_not_run(tmp_path: Path) -> None:
    _result(tmp_path, "results/honest/dft-plain-paper-test.json",
            [({}, True)] * 46 + [({}, False)] * 4, {"split": "test", "realism": "paper"})
    # one file, two variants: only the box trials fill the box row
    _result(tmp_path, "results/honest/neat-generalization-box-ideal-paper.json",
            [({"bbox": True}, True)] * 9 + [({"bbox": True}, False)] + [({"bbox": False}, False)] * 10,
            {})
    text = render(tmp_path)
    row = next(line for line in text.splitlines() if line.startswith("| dft-plain |"))
    # 46/50 with its Wilson interval: centre 0.8900, half width 0.0784 -> (0.8116, 0.9685)
    assert row.split(" | ")[-1] == "46/50 = 92.0 % (81.2–96.8); collision 4 |"
    assert row.count("not run") == 3
    box = next(line for line in text.splitlines() if line.startswith("| neat-generalization, box |"))
    assert "9/10 = 90.0 %" in box
    assert "`results/honest/dft-plain-paper-test.json` (split test, MuJoCo 4.1.0, 01234567)" in text


def test_the_marked_block_is_rewritten_and_the_rest_kept(tmp_path: Path) -> None:
    doc = tmp_path / "results.md"
    doc.write_text(f"# Results\nbefore\n{BEGIN}\nold numbers\n{END}\nafter\n", encoding="utf-8")
    write_into(doc, tmp_path)
    text = doc.read_text(encoding="utf-8")
    assert text.startswith(f"# Results\nbefore\n{BEGIN}\n#### Paper 000")
    assert text.endswith(f"{END}\nafter\n") and "old numbers" not in text


def test_a_document_without_the_markers_is_refused_untouched(tmp_path: Path) -> None:
    doc = tmp_path / "results.md"
    doc.write_text("no markers\n", encoding="utf-8")
    with pytest.raises(ResultFileError, match="needs one"):
        write_into(doc, tmp_path)
    assert doc.read_text(encoding="utf-8") == "no markers\n"
