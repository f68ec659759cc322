"""``model.keep_freed_memory``: freed blocks stay with the process for the next allocation, so
a studio's next rasterizer step or rendering does not fault its memory in page by page again."""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

PROBE = r"""
import resource, torch
from model import keep_freed_memory

def faults():
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(20):
        x = torch.ones(4 << 20)  # 16 MB, every page written
        del x
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before

first = faults()
assert keep_freed_memory()
faults()  # the first block is faulted in once
print(first, faults())
"""


def test_a_freed_block_is_reused_without_faulting_its_pages_in_again():
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=120,
                         check=True, cwd=ROOT)
    default, kept = map(int, out.stdout.split())
    assert default > 20 * 1000, default  # glibc's default: each 16 MB block mapped afresh (4,096 pages)
    assert kept < default / 20, (default, kept)
