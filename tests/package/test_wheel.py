"""symfish from a built wheel, installed into a fresh virtual environment outside the checkout.

The wheel is built from a copy of the package's sources (so the checkout gets
no ``build/`` folder), installed with ``--no-deps`` into a new venv whose only
link to the test environment is a ``.pth`` line naming that environment's
site-packages for the dependencies (no download). Every command then runs from
a folder outside the checkout, with no ``PYTHONPATH``: the scenarios, model
files, recordings and firmware sources it needs must come from the wheel.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path

import pytest

import symfish
from symfish.link.board import Board
from symfish.link.simulator import SimulatedBoard

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ("pyproject.toml", "README.md", "symfish", "ocp", "codegen/firmware")
SKIP = shutil.ignore_patterns("__pycache__", "*.so", "*.o", "*.elf", "*.hex", "build")


@dataclass(frozen=True)
class Installed:
    """A venv with the wheel installed, and a working folder outside the checkout."""

    wheel: Path
    venv: Path
    work: Path

    def run(self, *args: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [str(self.venv / "bin" / args[0]), *args[1:]],
            cwd=self.work,
            env=_clean_env(),
            capture_output=True,
            text=True,
            timeout=timeout,
        )

    def package_path(self, *parts: str) -> Path:
        out = self.run("python", "-c", "import symfish, pathlib; print(pathlib.Path(symfish.__file__).parent)")
        assert out.returncode == 0, out.stderr
        return Path(out.stdout.strip()).joinpath(*parts)


def _clean_env() -> dict[str, str]:
    """The environment without what would point a process at the checkout's symfish."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}


def _copy_sources(dest: Path) -> Path:
    for name in SOURCES:
        src, dst = ROOT / name, dest / name
        if src.is_dir():
            shutil.copytree(src, dst, symlinks=True, ignore=SKIP)
        else:
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)
    return dest


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Installed:
    root = tmp_path_factory.mktemp("wheel")
    src = _copy_sources(root / "src")
    pip = [sys.executable, "-m", "pip", "-q", "--disable-pip-version-check"]
    built = subprocess.run(
        [*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", str(root / "dist"), str(src)],
        capture_output=True,
        text=True,
        timeout=600,
        env=_clean_env(),
    )
    assert built.returncode == 0, built.stderr
    wheel = next((root / "dist").glob("symfish-*.whl"))
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=300)
    done = subprocess.run(
        [*pip, "--python", str(venv / "bin" / "python"), "install", "--no-deps", "--no-index", str(wheel)],
        capture_output=True,
        text=True,
        timeout=600,
        env=_clean_env(),
    )
    assert done.returncode == 0, done.stderr
    # after the install: pip would take the test environment's symfish for this one
    purelib = next((venv / "lib").glob("python*/site-packages"))
    (purelib / "_test_dependencies.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    (root / "work").mkdir()
    return Installed(wheel, venv, root / "work")


def test_the_wheel_carries_what_the_cli_runs_from(installed):
    names = set(zipfile.ZipFile(installed.wheel).namelist())
    for name in (
        "symfish/resources/ocp/paper_p2p.toml",
        "symfish/resources/ocp/models/slim5.toml",
        "symfish/resources/firmware/Makefile",
        "symfish/resources/firmware/src/main.c",
        "symfish/resources/firmware/sim/harness.c",
        "symfish/models/paper_fish.toml",
        "symfish/data/fishsim/markers_f1_00.csv",
        "symfish/data/fishsim/LICENSE",
    ):
        assert name in names, name
    assert not any(n.startswith(("tests/", "ocp/", "codegen/")) for n in names)
    package = installed.package_path()
    assert package.is_relative_to(installed.venv) and not package.is_relative_to(ROOT)
    version = installed.run("python", "-c", "import importlib.metadata as m; print(m.version('symfish'))")
    assert installed.wheel.name.startswith(f"symfish-{symfish.__version__}-")  # one source: symfish/__init__
    assert version.stdout.strip() == symfish.__version__
    assert installed.run("symfish", "--version").stdout.strip() == f"symfish {symfish.__version__}"


def test_the_installed_demo_runs_its_quick_pipeline(installed):
    out = installed.run("symfish", "demo", "--quick", "--out", "demo")
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    folder = installed.work / "demo"
    assert (folder / "optimize" / "result.json").is_file()  # stage 5 read the bundled scenario
    assert (folder / "optimize" / "paper_p2p_table.h").is_file()


def test_the_installed_package_exports_and_flashes_a_simulated_board(installed):
    tools = [t for t in ("make", "avr-gcc", "avr-objcopy", "gcc") if shutil.which(t) is None]
    if tools or not Path("/usr/include/simavr/sim_avr.h").is_file():
        (pytest.fail if os.environ.get("CI") == "true" else pytest.skip)(f"toolchain missing: {tools}")
    out = installed.run("symfish", "export", "paper_fish", "--format", "h", "--mcu", "mega", "--out", "gait.h")
    assert out.returncode == 0, out.stderr
    firmware, build = installed.package_path("resources", "firmware"), installed.work / "fw"
    harness = subprocess.run(
        ["make", "-s", "-C", str(firmware), f"BUILD={build}", "harness"], capture_output=True, text=True, timeout=600
    )
    assert harness.returncode == 0, harness.stderr
    assert not (firmware / "build").exists()  # nothing is written into the installed package
    image = installed.run(
        "python",
        "-c",
        "import sys; from symfish.link.flash import build_firmware; print(build_firmware('gait.h', 'mega', 'fw'))",
    )
    assert image.returncode == 0, image.stderr
    avrdude = installed.work / "avrdude"
    avrdude.write_text("#!/bin/sh\nexit 0\n")
    avrdude.chmod(0o755)
    elf = Path(image.stdout.strip()).with_suffix(".elf")
    with SimulatedBoard(build / "host" / "harness", elf, "atmega2560") as sim:
        with Board(sim.port) as board:
            board.stop()
        out = installed.run(
            "symfish",
            "flash",
            "gait.h",
            "--mcu",
            "mega",
            "--port",
            sim.port,
            "--avrdude",
            str(avrdude),
            "--build",
            "fw",
        )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "flashed" in out.stdout and "atmega2560" in out.stdout


def test_the_installed_package_identifies_the_bundled_recordings(installed):
    data = installed.package_path("data", "fishsim")
    out = installed.run(
        "symfish",
        "identify",
        "srl_tendon_fish",
        "--markers",
        str(data / "markers_f1_00.csv"),
        "--markers",
        str(data / "markers_f1_75.csv"),
        "--fps",
        "60",
        "--scale",
        "0,1=0.142",
        "--head",
        "0,1",
        "--out",
        "calib",
    )
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert sorted(p.suffix for p in (installed.work / "calib").glob("*.toml"))
