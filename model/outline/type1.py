"""Type 1 decryption at array speed.

fontTools decrypts Type 1 fonts (the ``eexec`` section and every charstring) one byte at a
time in Python, which makes a Type 1 file ~30× slower to read than a TrueType one. The
cipher's key update is affine, R' = 52845·R + (52845·c + 22719) mod 2¹⁶, with c the cipher
byte, so all keys follow from a prefix scan of affine maps, computed here with numpy.
``install()`` routes fontTools' ``eexec.decrypt`` here (short inputs through a tight loop); results are
bit-identical (tested against fontTools' own routine).
"""
from __future__ import annotations

import numpy as np
from fontTools.misc import eexec

_A, _B = 52845, 22719
_MASK = 0xFFFF
_original = None


def decrypt(cipher: bytes, key: int):
    c = np.frombuffer(bytes(cipher), dtype=np.uint8).astype(np.uint32)
    n = len(c)
    if n == 0:
        return b"", int(key)
    # map i: r -> a_i r + b_i (the key update after byte i); inclusive prefix composition
    a = np.full(n, _A, np.uint32)
    b = (c * _A + _B) & _MASK
    d = 1
    while d < n:
        a_prev, b_prev = a[:-d], b[:-d]
        a_cur, b_cur = a[d:], b[d:]
        b_new = (a_cur * b_prev + b_cur) & _MASK
        a_new = (a_cur * a_prev) & _MASK
        a = np.concatenate([a[:d], a_new])
        b = np.concatenate([b[:d], b_new])
        d *= 2
    after = (a * np.uint32(key) + b) & _MASK  # key after byte i
    before = np.concatenate([[key], after[:-1]]).astype(np.uint32)
    plain = (c ^ (before >> 8)) & 0xFF
    return plain.astype(np.uint8).tobytes(), int(after[-1])


def _decrypt_short(cipher, key):
    # charstrings are short: a plain loop beats the scan's fixed cost there
    out = bytearray(len(cipher))
    for i, c in enumerate(bytes(cipher)):
        out[i] = c ^ (key >> 8)
        key = ((c + key) * _A + _B) & _MASK
    return bytes(out), key


def _dispatch(cipher, key):
    if len(cipher) < 512:
        return _decrypt_short(cipher, key)
    return decrypt(cipher, key)


def install():
    """Route fontTools' Type 1 decryption through the array version (idempotent)."""
    global _original
    if _original is None:
        _original = eexec.decrypt
        eexec.decrypt = _dispatch
