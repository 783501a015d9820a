# @package _global_
# The defaults of docs/model.md: the paper's equations, the reference's
# values where the paper is silent, and the reference's 2 Hz decisions.
profile_name: default
