"""What a job is: its identity (the config hash, a training's fingerprint, run and folder names:
:mod:`wfmon.jobs.identity`)."""
