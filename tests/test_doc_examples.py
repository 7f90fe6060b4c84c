"""Every Python code block of the README and of docs/ runs as written, each on its own in
a fresh interpreter (imports included), so the docs cannot rot."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCKS = [(doc, k, block) for doc in DOCS for k, block in enumerate(re.findall(r"```python\n(.*?)```", doc.read_text(encoding="utf-8"), re.S))]


def test_the_docs_have_examples() -> None:
    assert sum(doc.name == "README.md" for doc, _, _ in BLOCKS) >= 4, "the README's Gymnasium, PettingZoo, SB3 and TorchRL examples"


@pytest.mark.parametrize(("doc", "k", "block"), BLOCKS, ids=[f"{d.name}-{k}" for d, k, _ in BLOCKS])
def test_example_runs(doc: Path, k: int, block: str, tmp_path: Path) -> None:
    if "stable_baselines3" in block:
        pytest.importorskip("stable_baselines3")
    if "torchrl" in block:
        pytest.importorskip("torchrl")
    script = tmp_path / f"{doc.stem}_{k}.py"
    script.write_text(block, encoding="utf-8")
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert r.returncode == 0, f"{doc.name} block {k} failed:\n{block}\n{r.stderr[-3000:]}"
