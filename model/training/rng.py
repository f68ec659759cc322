"""Random-number states saved in a checkpoint so that ``--resume`` goes on exactly where a run
stopped: torch's and Python's global generators, and a numpy ``Generator`` (the batch
stream), each as plain lists, strings and numbers that ``torch.load(weights_only=True)``
accepts."""
from __future__ import annotations

import random

import numpy as np
import torch


def rng_state():
    return {"torch": torch.get_rng_state(), "python": list(random.getstate()[1]),
            "python_version": random.getstate()[0], "python_gauss": random.getstate()[2]}


def set_rng_state(s):
    torch.set_rng_state(s["torch"])
    random.setstate((s["python_version"], tuple(s["python"]), s["python_gauss"]))


def numpy_rng_state(gen: np.random.Generator):
    st = gen.bit_generator.state
    return {"bit_generator": st["bit_generator"], "s": str(st["state"]["state"]), "inc": str(st["state"]["inc"]),
            "has_uint32": st["has_uint32"], "uinteger": st["uinteger"]}


def set_numpy_rng_state(gen, s):
    gen.bit_generator.state = {"bit_generator": s["bit_generator"],
                               "state": {"state": int(s["s"]), "inc": int(s["inc"])},
                               "has_uint32": s["has_uint32"], "uinteger": s["uinteger"]}
