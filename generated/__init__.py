# GENERATED FILE - DO NOT EDIT.
# Generator: derive (polevault symbolic stage); regenerate with `make regenerate-equations` (python -m derive).
# SymPy version: 1.14.0
# Input hash: bfc8455b0ccf1c40f84c46d73724e0acc13480fd7893b82ba389125e0e45878b
"""Generated Numba kernels of polevault (installed as ``polevault.generated``).

Every module here is written by ``python -m derive``; never edit them by hand.
"""

INPUT_HASH = 'bfc8455b0ccf1c40f84c46d73724e0acc13480fd7893b82ba389125e0e45878b'
