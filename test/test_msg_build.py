"""The ghv_msgs build: a real rosidl build, and a broken .msg fails in rosidl with its message."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from conftest import REPO

import ghv_msgs.msg


def test_every_msg_file_is_generated_and_has_a_header():
    names = sorted(p.stem for p in (REPO / "msg_defs" / "msg").glob("*.msg"))
    assert len(names) >= 10
    for name in names:
        cls = getattr(ghv_msgs.msg, name)
        msg = cls()
        assert hasattr(msg, "header"), f"{name} has no std_msgs/Header"
        text = (REPO / "msg_defs" / "msg" / f"{name}.msg").read_text()
        assert "std_msgs/Header header" in text


def test_unit_is_stated_for_every_float_field():
    for path in (REPO / "msg_defs" / "msg").glob("*.msg"):
        for line in path.read_text().splitlines():
            code = line.split("#", 1)[0].split()
            if code and code[0].startswith("float") and "=" not in line:
                assert "#" in line, f"{path.name}: field {code[1]} has no unit comment"


def test_broken_msg_fails_in_rosidl_not_at_import(tmp_path):
    src = tmp_path / "msg_defs"
    shutil.copytree(REPO / "msg_defs", src, ignore=shutil.ignore_patterns("build"))
    (src / "msg" / "Broken.msg").write_text("std_msgs/Header header\nfloat64 BadFieldName  # ft\n")
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-build-isolation", "--no-deps", "-w",
         str(tmp_path / "wheels"), str(src)],
        capture_output=True, text=True, timeout=600,
    )
    out = result.stdout + result.stderr
    assert result.returncode != 0
    assert "BadFieldName" in out and "invalid field name" in out.lower(), out[-4000:]
    assert "ImportError" not in out
    assert not list((tmp_path / "wheels").glob("*.whl")) if (tmp_path / "wheels").exists() else True
