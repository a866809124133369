# GENERATED FILE - DO NOT EDIT.
# Generator: derive (polevault symbolic stage); regenerate with `make regenerate-equations` (python -m derive).
# SymPy version: 1.14.0
# Input hash: 21141f058de5a8524ce234a69b92a56f0dbd3959632efe17cc631823f7b80c81
"""Generated Numba kernels of polevault (installed as ``polevault.generated``).

Every module here is written by ``python -m derive``; never edit them by hand.
"""

INPUT_HASH = '21141f058de5a8524ce234a69b92a56f0dbd3959632efe17cc631823f7b80c81'
