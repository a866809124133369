# GENERATED FILE - DO NOT EDIT.
# Generator: derive (polevault symbolic stage); regenerate with `make regenerate-equations` (python -m derive).
# SymPy version: 1.14.0
# Input hash: 5e6d91d432542bda4f26f11370036959e1ff449717680f43fc574200a7a1bfb0
"""Generated Numba kernels of polevault (installed as ``polevault.generated``).

Every module here is written by ``python -m derive``; never edit them by hand.
"""
