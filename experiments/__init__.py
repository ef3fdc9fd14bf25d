"""The paper's experiments as sweeps of LeRobot runs.

`paramskill-sweep` runs them; `python -m experiments.report` writes `docs/results.md` from the stored results.
"""
