# GENERATED FILE - DO NOT EDIT.
# Generator: derive (polevault symbolic stage); regenerate with `make regenerate-equations` (python -m derive).
# SymPy version: 1.14.0
# Input hash: edaebf430f9b08ccc2cf6160a13ed28d89872cd13694cd3a9806fbdc4255a3b5
"""Generated Numba kernels of polevault (installed as ``polevault.generated``).

Every module here is written by ``python -m derive``; never edit them by hand.
"""

INPUT_HASH = 'edaebf430f9b08ccc2cf6160a13ed28d89872cd13694cd3a9806fbdc4255a3b5'
