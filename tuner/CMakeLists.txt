# Tuner: nothing yet.
