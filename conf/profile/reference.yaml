# @package _global_
# Every choice of the authors' reference implementation (SPEC "reference").
profile_name: reference
fire:
  ignition: additive
