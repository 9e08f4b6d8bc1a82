"""The module-cycle rule (docs/design.md, section 1): no two modules of one crate of the
workspace import each other, directly or through others. `scripts/module-cycles.py` finds
the cycles; these tests run it on the repository (it must find none) and on tiny crate
trees made here (it must find a planted cycle, and must not count a facade's re-exports)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "module-cycles.py"


def run(root: Path):
    return subprocess.run([sys.executable, str(SCRIPT), str(root)], capture_output=True, text=True, timeout=120)


def crate_tree(tmp: Path, files: dict) -> Path:
    """A workspace with one library crate `tiny` holding `files` (path under src -> text)."""
    (tmp / "Cargo.toml").write_text('[workspace]\nmembers = ["tiny"]\n')
    (tmp / "tiny" / "src").mkdir(parents=True)
    (tmp / "tiny" / "Cargo.toml").write_text('[package]\nname = "tiny"\nversion = "0.1.0"\nedition = "2021"\n')
    for rel, text in files.items():
        p = tmp / "tiny" / "src" / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return tmp


def test_the_workspace_has_no_module_cycle():
    r = run(ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert " 0 cycles" in r.stdout, r.stdout


def test_a_planted_cycle_is_found(tmp_path):
    root = crate_tree(
        tmp_path,
        {
            "lib.rs": "pub mod shapes;\npub mod draw;\n",
            "shapes/mod.rs": "pub mod circle;\n",
            # circle -> draw -> circle, through a `use` one way and a path the other.
            "shapes/circle.rs": "use crate::draw::Pen;\npub struct Circle(pub Pen);\n",
            "draw.rs": "pub struct Pen;\npub fn draw(c: &crate::shapes::circle::Circle) -> usize { let _ = c; 1 }\n",
        },
    )
    r = run(root)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "cycle in tiny (lib): crate::draw, crate::shapes::circle" in r.stdout, r.stdout
    assert "crate::shapes::circle -> crate::draw" in r.stdout, r.stdout
    assert "crate::draw -> crate::shapes::circle" in r.stdout, r.stdout


def test_a_facade_and_comments_are_no_cycle(tmp_path):
    root = crate_tree(
        tmp_path,
        {
            # The root re-exports its children; a child naming the re-export depends on the
            # module that defines it, not on the root. Comments and strings are not code.
            "lib.rs": "mod a;\nmod b;\npub use a::Alpha;\npub use b::Beta;\n",
            "a.rs": "// crate::b::Beta in a comment\npub struct Alpha;\npub const S: &str = \"crate::b::Beta\";\n",
            "b.rs": "use crate::Alpha;\npub struct Beta(pub Alpha);\n",
        },
    )
    r = run(root)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "0 cycles" in r.stdout, r.stdout
