"""The systemd units: systemd-analyze verify and security, and the settings that matter."""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tactile_hil.settings import ENV_PREFIX, RunSettings

UNITS = Path(__file__).parents[1] / "systemd"
INSTALLED_AT = "/opt/tactile-hil/venv/bin/tactile-hil"
ANALYZE = shutil.which("systemd-analyze")
needs_analyze = pytest.mark.skipif(
    ANALYZE is None,
    reason="systemd-analyze not installed (Debian: apt-get install systemd)",
)


def _parse(path: Path) -> dict[str, list[tuple[str, str]]]:
    """Sections of a unit file, keeping repeated keys (DeviceAllow=, Environment=) in order."""
    sections: dict[str, list[tuple[str, str]]] = {}
    current: list[tuple[str, str]] = []
    for line in path.read_text().splitlines():
        line = line.strip()
        if not line or line.startswith(("#", ";")):
            continue
        if line.startswith("["):
            current = sections.setdefault(line.strip("[]"), [])
        else:
            key, _, value = line.partition("=")
            current.append((key, value))
    return sections


def _values(unit: dict[str, list[tuple[str, str]]], section: str, key: str) -> list[str]:
    return [v for k, v in unit[section] if k == key]


def _one(unit: dict[str, list[tuple[str, str]]], section: str, key: str) -> str:
    (value,) = _values(unit, section, key)
    return value


@pytest.mark.parametrize("name", ["tactile-hil.service", "tactile-hil@.service"])
def test_key_settings(name: str) -> None:
    unit = _parse(UNITS / name)
    expected = {
        "Type": "notify",
        "NotifyAccess": "main",
        "WatchdogSec": "5s",
        "Restart": "on-failure",
        "NoNewPrivileges": "yes",
        "ProtectSystem": "strict",
        "ProtectHome": "yes",
        "PrivateTmp": "yes",
        "DevicePolicy": "closed",
        "StandardOutput": "journal",
        "DynamicUser": "yes",
        "CapabilityBoundingSet": "",
    }
    for key, value in expected.items():
        assert _one(unit, "Service", key) == value, key
    devices = _values(unit, "Service", "DeviceAllow")
    assert set(devices) == {"char-ttyUSB rw", "char-ttyACM rw", "/dev/ptmx rw", "char-pts rw"}
    assert _one(unit, "Service", "StateDirectory").startswith("tactile-hil")
    assert _one(unit, "Service", "RuntimeDirectory").startswith("tactile-hil")
    assert _one(unit, "Service", "RuntimeDirectoryMode") == "0700"
    assert _one(unit, "Install", "WantedBy") == "multi-user.target"


@pytest.mark.parametrize("name", ["tactile-hil.service", "tactile-hil@.service"])
def test_exec_start_and_environment_are_what_the_cli_accepts(name: str) -> None:
    from tactile_hil.cli import build_parser

    unit = _parse(UNITS / name)
    argv = shlex.split(_one(unit, "Service", "ExecStart").replace("%i", "c172p"))
    assert argv[0] == INSTALLED_AT
    args = build_parser().parse_args(argv[1:])
    assert args.command == "run"
    if "@" in name:
        assert args.aircraft == "c172p"  # one instance per aircraft config
    for assignment in _values(unit, "Service", "Environment"):
        key = assignment.partition("=")[0]
        if key != "TACTILE_HIL_CONFIG":  # the config root, read by tactile_hil.config.loader
            assert key.removeprefix(ENV_PREFIX).lower() in RunSettings.model_fields, key


def test_the_template_differs_only_where_the_instance_matters() -> None:
    plain = (UNITS / "tactile-hil.service").read_text().splitlines()
    template = (UNITS / "tactile-hil@.service").read_text().splitlines()
    changed = [b for a, b in zip(plain, template, strict=True) if a != b]
    assert all("%i" in line or line.startswith("#") for line in changed), changed


def _installable_copy(tmp_path: Path) -> Path:
    """The units with ExecStart pointing at this checkout's command (verify checks it exists)."""
    here = shutil.which("tactile-hil", path=str(Path(sys.executable).parent)) or "/bin/true"
    for name in ("tactile-hil.service", "tactile-hil@.service"):
        text = (UNITS / name).read_text().replace(INSTALLED_AT, here)
        (tmp_path / name).write_text(text)
    shutil.copy(tmp_path / "tactile-hil@.service", tmp_path / "tactile-hil@c172p.service")
    return tmp_path


@needs_analyze
def test_systemd_analyze_verify(tmp_path: Path) -> None:
    where = _installable_copy(tmp_path)
    assert ANALYZE is not None
    done = subprocess.run(
        [ANALYZE, "verify", "--man=no", "tactile-hil.service", "tactile-hil@c172p.service"],
        cwd=where,
        capture_output=True,
        text=True,
    )
    # verify exits 0 on unknown keys and bad values (it only warns): stderr must be empty too.
    assert done.returncode == 0 and done.stderr == "", done.stderr


@needs_analyze
@pytest.mark.parametrize("name", ["tactile-hil.service", "tactile-hil@c172p.service"])
def test_systemd_analyze_security_exposure(tmp_path: Path, name: str) -> None:
    where = _installable_copy(tmp_path)
    assert ANALYZE is not None
    done = subprocess.run(
        [ANALYZE, "security", "--offline=true", "--no-pager", str(where / name)],
        capture_output=True,
        text=True,
    )
    if "--offline" in done.stderr and "unrecognized" in done.stderr:
        pytest.skip("systemd-analyze older than v250 has no security --offline")
    found = re.search(r"Overall exposure level for \S+: (\d+\.\d+)", done.stdout)
    assert found is not None, done.stdout[-500:] + done.stderr
    assert float(found.group(1)) <= 2.0  # 0 = fully sandboxed, 10 = not at all
