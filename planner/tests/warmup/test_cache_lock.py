"""Two processes saving many signatures of one kernel into numba's cache at once lose none."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from numba.core.caching import IndexDataCacheFile

# Saves 60 entries ("<prefix><i>" -> its own data) into one kernel's index, as numba would
# save 60 signatures of one kernel, with the lock of planner.warmup.cache_lock.
_SAVER = """
import sys
from numba.core.caching import IndexDataCacheFile
from planner.warmup.cache_lock import serialise_cache_writes

folder, prefix = sys.argv[1], sys.argv[2]
assert serialise_cache_writes()
index = IndexDataCacheFile(folder, "kernel-1.py311", ("stamp", 1))
for i in range(60):
    index.save(f"{prefix}{i}", f"code of {prefix}{i}")
"""


def test_two_processes_saving_one_kernels_signatures_at_once_keep_every_entry(tmp_path: Path):
    savers = [
        subprocess.Popen([sys.executable, "-c", _SAVER, str(tmp_path), prefix])
        for prefix in ("a", "b")
    ]
    assert [saver.wait(timeout=300) for saver in savers] == [0, 0]
    index = IndexDataCacheFile(str(tmp_path), "kernel-1.py311", ("stamp", 1))
    for key in [f"{prefix}{i}" for prefix in "ab" for i in range(60)]:
        assert index.load(key) == f"code of {key}"  # its own code: no entry names another's
