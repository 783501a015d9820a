# Each decision, each aircraft banks -5 or +5 deg at random.
kind: random
