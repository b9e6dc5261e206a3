"""The memory guard: sizes, the machine's limit and the refusal message."""

import math
import os
import re
from pathlib import Path

import pytest

from drivetrain.errors import MemoryLimitError, ParameterError
from drivetrain.memory import (
    MEMORY_LIMIT_VARIABLE,
    check_memory,
    format_bytes,
    grid_samples,
    memory_limit,
    parse_size,
)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("8GB", 8e9),
        ("8 gb", 8e9),
        ("512MiB", 512 * 2**20),
        ("1.5GiB", 1.5 * 2**30),
        ("2e9", 2e9),
        ("4096", 4096.0),
        ("3kB", 3000.0),
        ("1TiB", 2.0**40),
    ],
)
def test_sizes_are_parsed_with_decimal_and_binary_units(text, expected):
    assert parse_size(text) == expected


@pytest.mark.parametrize("text", ["none", "None", "off", "unlimited"])
def test_none_means_no_limit(text):
    assert parse_size(text) == math.inf


@pytest.mark.parametrize("text", ["abc", "8 XB", "-1GB", "0", "GB", "1e9 1"])
def test_a_bad_setting_names_the_variable(text):
    with pytest.raises(ParameterError, match=MEMORY_LIMIT_VARIABLE):
        parse_size(text)


def test_format_bytes_uses_decimal_units():
    assert format_bytes(3.2e9) == "3.2 GB"
    assert format_bytes(1.6e11) == "160.0 GB"
    assert format_bytes(999) == "999 bytes"


def test_grid_samples_counts_both_ends():
    assert grid_samples(5.0, 1e-3) == 5001
    assert grid_samples(1e6, 1e-3) == 1_000_000_001


def test_the_setting_replaces_the_machine_limit(monkeypatch):
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "2GB")
    limit = memory_limit()
    assert limit.bytes == 2e9
    assert MEMORY_LIMIT_VARIABLE in limit.source
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "none")
    assert memory_limit().bytes == math.inf


@pytest.mark.skipif(not hasattr(os, "sysconf"), reason="POSIX memory figures")
def test_default_limit_is_half_the_memory_or_what_is_available(monkeypatch):
    """Half of SC_PHYS_PAGES * SC_PAGE_SIZE, or MemAvailable of /proc/meminfo if smaller
    (it changes between two readings: 20 % slack)."""
    monkeypatch.delenv(MEMORY_LIMIT_VARIABLE, raising=False)
    half = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") / 2
    expected = half
    meminfo = Path("/proc/meminfo")
    if meminfo.exists():
        kb = int(re.search(r"MemAvailable:\s+(\d+)", meminfo.read_text()).group(1))
        expected = min(half, kb * 1024)
    assert memory_limit().bytes == pytest.approx(expected, rel=0.2)


def test_refusal_names_the_estimate_and_the_limit(monkeypatch):
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "2GB")
    check_memory(1.9e9, "a small response")  # below: nothing happens
    with pytest.raises(MemoryLimitError) as info:
        check_memory(3.2e9, "the figure grid (400,000,001 points x 8 bytes)")
    text = str(info.value)
    assert text.startswith("the figure grid (400,000,001 points x 8 bytes) needs about 3.2 GB")
    assert "limit of 2.0 GB" in text and MEMORY_LIMIT_VARIABLE in text
    assert "\n" not in text
