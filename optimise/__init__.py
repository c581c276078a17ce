"""Method layer: the design space, the evaluation interface, Morris screening and
the calibration stages. Takes executors as arguments; never creates them."""
