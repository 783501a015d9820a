"""wfmon's Hydra configs, installed as the package ``wfmon.conf``."""
