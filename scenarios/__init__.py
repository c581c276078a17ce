"""Application layer: input files, runs, outputs, executors, the Python API and the command line.

Kept empty on purpose: the console entry point imports nothing heavy before it has installed its signal
handling, and ``import crosswind`` maps the Python API lazily (see ``package_root``).
"""
