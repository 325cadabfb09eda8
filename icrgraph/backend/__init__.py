"""The compiled kernels (:mod:`icrgraph.backend.kernels`), run by :mod:`icrgraph.compiled`.

Ordinary source, copied into the kernel cache and compiled there once per machine.
"""
