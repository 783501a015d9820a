"""The command line, the top of the package: the only code that imports :mod:`wfmon.bench` (the layers:
``tests/test_architecture.py``)."""
