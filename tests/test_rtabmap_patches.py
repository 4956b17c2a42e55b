"""mogaslam's changes to RTAB-Map's source apply exactly once, and refuse a source that does not read as expected."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from slam_runner.backends.rtabmap.locate import find_rtabmap
from slam_runner.backends.rtabmap.patches import PATCHES, PatchFailed, apply, patches_sha256


def _source(tmp_path: Path) -> Path:
    """A tree holding each patched file with the texts the patches expect, as the 0.23.8 source has them."""
    for patch in PATCHES:
        path = tmp_path / patch.path
        path.parent.mkdir(parents=True, exist_ok=True)
        before = path.read_text() if path.exists() else "// before\n"
        path.write_text(f"{before}{patch.old}// after\n")
    return tmp_path


def test_each_patch_applies_once_and_a_second_apply_changes_nothing(tmp_path):
    source = _source(tmp_path)
    assert sorted(apply(source)) == sorted({p.path for p in PATCHES})
    for patch in PATCHES:
        text = (source / patch.path).read_text()
        assert patch.new in text and text.count(patch.old) == patch.new.count(patch.old)
        assert patch.old in (source / f"{patch.path}.orig").read_text()  # the pristine text, kept beside it
    assert apply(source) == []


def test_a_tree_patched_by_earlier_patches_is_patched_anew_from_its_pristine_text(tmp_path):
    source = _source(tmp_path)
    apply(source)
    first = PATCHES[0]
    (source / first.path).write_text("// what an earlier version of the patch made of it\n")
    assert apply(source) == [first.path]
    assert first.new in (source / first.path).read_text()


def test_a_source_that_is_not_0_23_8_is_refused(tmp_path):
    source = _source(tmp_path)
    first = PATCHES[0]
    (source / first.path).write_text("// another version\n")
    with pytest.raises(PatchFailed, match=f"{first.path}: expected the text to patch exactly once, found it 0"):
        apply(source)


def test_the_installed_build_carries_the_patches():
    installed = find_rtabmap()
    if installed is None:
        pytest.skip("RTAB-Map is not installed")
    stamp = json.loads((installed.prefix / "mogaslam-install.json").read_text())
    assert stamp["patches_sha256"] == patches_sha256()
