"""The machine a measurement ran on, in one line (benchmarks and reports state it)."""

from __future__ import annotations

import os
import platform

__all__ = ["machine_description"]


def machine_description() -> str:
    """CPU model name, logical core count and Python version, e.g.
    ``"AMD EPYC 7B12, 2 logical cores, Python 3.11.7"``."""
    cpu = platform.processor() or platform.machine() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} logical cores, Python {platform.python_version()}"
