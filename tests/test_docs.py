"""The docs' generated tables are current (gains from the code, the ablation from the
recorded pass rates), and nothing in the repository's docs points outside it."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_generated_tables_are_current() -> None:
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "docs_tables.py"), "--check"], cwd=ROOT)
    assert r.returncode == 0, "generated tables of docs/controller.md, docs/reproduction.md, docs/baselines.md or the README are stale: run scripts/docs_tables.py"


def test_environment_tables_match_the_measured_returns() -> None:
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "env_returns.py"), "--check"], cwd=ROOT)
    assert r.returncode == 0, "docs/environments.md returns tables differ from docs/data/env_returns.json: run scripts/env_returns.py --tables"


def test_docs_stand_alone() -> None:
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        assert "shared/" not in text, f"{doc.name} refers to files outside the repository"
        for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text):
            if target.startswith(("http://", "https://")):
                continue
            assert (doc.parent / target).exists(), f"{doc.name}: link to {target} does not resolve"
