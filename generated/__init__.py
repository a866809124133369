# GENERATED FILE - DO NOT EDIT.
# Generator: derive (polevault symbolic stage); regenerate with `make regenerate-equations` (python -m derive).
# SymPy version: 1.14.0
# Input hash: 0198de481adbd05d48c543fc8cbaf070434f4abe527eb829efbf9aa8d9edeb79
"""Generated Numba kernels of polevault (installed as ``polevault.generated``).

Every module here is written by ``python -m derive``; never edit them by hand.
"""

INPUT_HASH = '0198de481adbd05d48c543fc8cbaf070434f4abe527eb829efbf9aa8d9edeb79'
