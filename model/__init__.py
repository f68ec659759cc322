import os


def cpu_threads(default: int | None = None) -> int:
    """Torch threads for the command-line tools: the core count, or DVF_THREADS where set
    (on a machine busy with a training run, one thread beats two that fight)."""
    return int(os.environ.get("DVF_THREADS", default or os.cpu_count() or 1))
