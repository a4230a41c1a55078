"""The firmware's frame parser, built for the host with sanitizers, under fuzzing."""

from __future__ import annotations

import json
import re
import subprocess
import time

import pytest

from tests.helpers.firmware import FIRMWARE, require


@pytest.fixture(scope="module")
def host_fuzz(tmp_path_factory):
    require(["make", "clang"])
    build = tmp_path_factory.mktemp("fuzz")
    proc = subprocess.run(
        ["make", "-s", "-C", str(FIRMWARE), f"BUILD={build}", "fuzz"], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    return build / "host"


def test_a_million_corrupted_frames_none_accepted(host_fuzz):
    t0 = time.monotonic()
    proc = subprocess.run(
        [str(host_fuzz / "corpus_run"), "1000000", "24301"], capture_output=True, text=True, timeout=120
    )
    wall = time.monotonic() - t0
    assert proc.returncode == 0, proc.stdout + proc.stderr
    stats = json.loads(proc.stdout)
    assert stats["frames"] == 1_000_000
    assert stats["valid_lost"] == 0  # every intact frame was accepted with its content
    assert stats["corrupted_accepted"] == 0
    kinds = ["bitflip", "truncated", "noise", "inserted", "deleted", "wrong_length"]
    assert all(stats[k] > 150_000 for k in kinds)
    assert "runtime error" not in proc.stderr  # UBSan
    assert wall < 60


def test_libfuzzer_finds_no_crash(host_fuzz, tmp_path):
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    proc = subprocess.run(
        [str(host_fuzz / "fuzz_frame"), "-max_total_time=15", "-runs=2000000", "-print_final_stats=1", str(corpus)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    runs = int(re.search(r"stat::number_of_executed_units:\s*(\d+)", proc.stderr).group(1))
    assert runs > 10_000
    assert "ERROR: AddressSanitizer" not in proc.stderr and "runtime error" not in proc.stderr
