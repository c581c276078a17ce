"""One module per kind of run: inputs in, a frozen result out (the CLI and the Python API print and return them)."""
