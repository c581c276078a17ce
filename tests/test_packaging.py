"""What a built wheel carries: every subpackage and the C export's templates (setup.cfg lists them by hand)."""

from __future__ import annotations

import configparser
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _config():
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    return cfg


def test_every_subpackage_is_listed():
    listed = set(_config()["options"]["packages"].split())
    found = {"crosswind." + ".".join(p.parent.relative_to(ROOT).parts)
             for top in ("symbolic", "scenarios", "optimise", "reports") for p in (ROOT / top).rglob("__init__.py")
             if p.parent.name != "package_root"}  # the root, installed as crosswind itself
    found.add("crosswind")
    assert found <= listed, sorted(found - listed)


def test_the_c_templates_are_package_data():
    from crosswind.symbolic.export.c_package import HAND_WRITTEN, HEADER

    data = _config()["options.package_data"]["crosswind.symbolic.export"]
    assert data.strip() == "c_template/*"
    for name in (*HAND_WRITTEN, HEADER):
        assert (ROOT / "symbolic" / "export" / "c_template" / name).is_file(), name
