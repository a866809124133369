"""Symbolic stage of polevault (build time only; the runtime never imports it).

``python -m derive`` derives the equations of motion of the pole-vault spring-mass model by
Lagrange's method, forms their sensitivity systems and event derivatives, and writes Numba kernels
into ``generated/``.  ``python -m derive --check`` fails when ``generated/`` has drifted.
"""
