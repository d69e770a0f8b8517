"""Bad input to scripts/vcan-vm and scripts/setup-vcan: one line saying what is wrong, non-zero exit.

These run natively (no VM is started: every case fails before qemu would).  The tier that
boots the VM is tests/socketcan, run by scripts/test through scripts/vcan-vm.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
VCAN_VM = ROOT / "scripts" / "vcan-vm"
SETUP_VCAN = ROOT / "scripts" / "setup-vcan"
BASH = shutil.which("bash") or "/bin/bash"


def run(script: Path, *args: str, path: str | None = None, **env: str) -> subprocess.CompletedProcess[str]:
    e = dict(os.environ, **env)
    if path is not None:
        e["PATH"] = path
    return subprocess.run([BASH, str(script), *args], capture_output=True, text=True, env=e, timeout=60)


def test_vcan_vm_without_a_command_prints_its_usage() -> None:
    out = run(VCAN_VM)
    assert out.returncode == 2
    assert out.stderr.startswith("scripts/vcan-vm [--timeout S] [--boot-timeout S] [--] COMMAND...")


def test_vcan_vm_refuses_a_timeout_that_is_not_whole_seconds() -> None:
    out = run(VCAN_VM, "--timeout", "1.5m", "true")
    assert (out.returncode, out.stderr) == (
        2,
        "vcan-vm: --timeout/--boot-timeout must be whole seconds, got '1.5m'/'120'\n",
    )


def test_vcan_vm_without_qemu_names_the_debian_package(tmp_path: Path) -> None:
    (tmp_path / "dirname").symlink_to(shutil.which("dirname") or "/usr/bin/dirname")
    out = run(VCAN_VM, "true", path=str(tmp_path))
    assert (out.returncode, out.stdout, out.stderr) == (
        3,
        "",
        "vcan-vm: qemu-system-x86_64 not found: install the Debian package qemu-system-x86 "
        "(apt-get install qemu-system-x86)\n",
    )


def test_vcan_vm_refuses_a_cache_the_vm_cannot_see(tmp_path: Path) -> None:
    cache = Path("/dev/shm") / f"hilbench-test-{os.getpid()}"
    try:
        out = run(VCAN_VM, "true", VCAN_VM_CACHE=str(cache))
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    if shutil.which("qemu-system-x86_64") is None:
        pytest.skip("qemu not installed: the qemu check comes first")
    assert out.returncode == 2
    assert out.stderr == (
        f"vcan-vm: cache {cache} is VM-private inside the VM (/run, /dev are tmpfs there): "
        "set VCAN_VM_CACHE elsewhere\n"
    )


@pytest.mark.parametrize("args", [("0",), ("65",), ("two",), ("1", "2")])
def test_setup_vcan_refuses_a_bad_count(args: tuple[str, ...]) -> None:
    out = run(SETUP_VCAN, *args)
    assert (out.returncode, out.stdout) == (1, "")
    assert (
        out.stderr
        == f"setup-vcan: usage: scripts/setup-vcan [N] (N = number of interfaces, 1..64; got '{' '.join(args)}')\n"
    )


def test_setup_vcan_refuses_a_bad_txqueuelen() -> None:
    out = run(SETUP_VCAN, "1", VCAN_TXQUEUELEN="big")
    assert (out.returncode, out.stderr) == (1, "setup-vcan: VCAN_TXQUEUELEN must be a whole number, got 'big'\n")


def test_setup_vcan_without_ip_names_the_debian_package(tmp_path: Path) -> None:
    out = run(SETUP_VCAN, "1", path=str(tmp_path))
    assert (out.returncode, out.stderr) == (
        1,
        "setup-vcan: no 'ip' command: install the Debian package iproute2 (apt-get install iproute2)\n",
    )


@pytest.mark.skipif(
    os.path.isdir("/sys/module/vcan") or os.geteuid() != 0, reason="needs root on a kernel without the vcan module"
)
def test_setup_vcan_on_a_kernel_without_vcan_says_what_to_do() -> None:
    out = run(SETUP_VCAN)
    if out.returncode == 0:
        pytest.skip("this kernel could load vcan after all")
    kernel = os.uname().release
    assert (out.returncode, out.stderr) == (
        1,
        f"setup-vcan: kernel {kernel} has no vcan module (modprobe vcan failed): install its extra modules "
        f"(e.g. linux-modules-extra-{kernel}) or run the tier in scripts/vcan-vm\n",
    )
