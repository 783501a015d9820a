"""Composition: the config schemas, what identifies a run, building the pieces a config names, plug-ins, and
the memory check. Below both the commands (:mod:`wfmon.app`) and the RL envs (:mod:`wfmon.envs`)."""
