"""``wfmon bench``: the benchmarks (:mod:`wfmon.bench.suite`), their child processes (:mod:`wfmon.bench.child`)
and the trainer as it was, their reference (:mod:`wfmon.bench.baseline_trainer`). Only the command line imports
this package; nothing it measures imports it."""
