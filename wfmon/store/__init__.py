"""The results store that the harness writes through: a job folder's ``episodes.csv``, append-only, locked and
atomic (:mod:`wfmon.store.episodes`); :mod:`wfmon.analysis` reads it back."""
